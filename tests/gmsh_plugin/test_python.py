"""hexframe_gmsh from Python (/usr/bin/python3 with Debian's python3-gmsh).

Drives hexframe_gmsh.optimize on the in-process Gmsh model after
gmsh.model.mesh.generate(3), and checks the report, the model's nodes on the
CAD, option errors and a failing call that leaves Gmsh usable. Needs
PYTHONPATH=<build>/python (set by ctest).
"""
import math
import os
import sys
import unittest

import gmsh
import hexframe_gmsh


def box_minus_cylinder(size):
    gmsh.model.add("box_minus_cylinder")
    box = gmsh.model.occ.addBox(0, 0, 0, 2, 1, 1)
    cyl = gmsh.model.occ.addCylinder(1, 0.5, -0.5, 0, 0, 2, 0.25)
    gmsh.model.occ.cut([(3, box)], [(3, cyl)])
    gmsh.model.occ.synchronize()
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.model.mesh.generate(3)


class OptimizeInProcess(unittest.TestCase):
    def setUp(self):
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)

    def tearDown(self):
        gmsh.finalize()

    def test_report_and_nodes_on_cad(self):
        box_minus_cylinder(0.4)
        hex_tags, _ = gmsh.model.mesh.getElementsByType(5)
        report = hexframe_gmsh.optimize(alpha=100, beta=100, max_iter=10)
        self.assertIsInstance(report, dict)
        self.assertEqual(report["hexes"], len(hex_tags))
        self.assertEqual(report["output"]["inverted"], 0)
        self.assertGreater(report["output"]["min_sj"], report["input"]["min_sj"])
        self.assertFalse(report["kept_input"])
        g = report["gmsh"]
        self.assertFalse(g["discrete"])
        self.assertGreater(g["nodes_written"], 0)
        self.assertEqual(g["corners"] + g["features"] + g["surfaces"] + g["interior"] + g["fixed"],
                         report["vertices"])
        # Every surface node is on its surface, and its uv gives its position,
        # except the nodes the report lists as left off the CAD (within the
        # default bound, 0.005 of the diagonal).
        off = {o["node"]: o["distance"] for o in g["off_cad"]}
        self.assertEqual(len(off), g["nodes_off_cad"])
        for d in off.values():
            self.assertLessEqual(d, 0.005 * (1 + 1e-9))
        for dim, tag in gmsh.model.getEntities(2):
            tags, xyz, uv = gmsh.model.mesh.getNodes(dim, tag)
            if len(tags) == 0:
                continue
            closest, _ = gmsh.model.getClosestPoint(dim, tag, xyz)
            value = gmsh.model.getValue(dim, tag, uv)
            for i in range(len(xyz)):
                if int(tags[i // 3]) in off:
                    continue
                self.assertLess(abs(closest[i] - xyz[i]), 1e-9)
                self.assertLess(abs(value[i] - xyz[i]), 1e-9)

    def test_progress_and_cancel(self):
        box_minus_cylinder(0.5)
        calls = []
        report = hexframe_gmsh.optimize(
            progress=lambda stage, it, n, min_sj, inv: calls.append((stage, it, n, min_sj, inv)))
        self.assertGreater(len(calls), 0)
        for stage, it, n, min_sj, inv in calls:
            self.assertIn(stage, ("frame", "untangle", "polish"))
            self.assertGreaterEqual(it, 1)
            self.assertTrue(math.isfinite(min_sj))
        self.assertFalse(report["cancelled"])

        gmsh.model.remove()
        box_minus_cylinder(0.5)
        seen = []

        def stop(*args):
            seen.append(args)
            return False
        report = hexframe_gmsh.optimize(progress=stop)
        self.assertEqual(len(seen), 1)
        self.assertTrue(report["cancelled"])
        self.assertGreaterEqual(report["output"]["min_sj"], report["input"]["min_sj"])

        def boom(*args):
            raise KeyError("from the callback")
        with self.assertRaises(KeyError):
            hexframe_gmsh.optimize(progress=boom)

    def test_bad_options(self):
        box_minus_cylinder(0.6)
        before = gmsh.model.mesh.getNodes()[1]
        # An unknown keyword is a TypeError naming it, whatever its value.
        with self.assertRaises(TypeError) as ctx:
            hexframe_gmsh.optimize(volumes=[1])
        self.assertTrue(str(ctx.exception).startswith('unknown option "volumes" (closest: '),
                        str(ctx.exception))
        with self.assertRaises(TypeError) as ctx:
            hexframe_gmsh.optimize(time_limt=5)
        self.assertIn("closest: time_limit", str(ctx.exception))
        with self.assertRaises(ValueError):
            hexframe_gmsh.optimize(max_iter=[1, 2])
        # The same bad values, the same messages as hexframe optimize,
        # hexframe-gmsh and wasm (the core's option registry).
        for kwargs, message in [
                ({"alpha": -5}, "option --alpha: -5 is out of range [0, inf)"),
                ({"feature_angle": 180}, "option --feature-angle: 180 is out of range (0, 180)"),
                ({"time_limit": -1}, "option --time-limit: -1 is out of range [0, inf)"),
                ({"method": "sideways"},
                 'option --method: expected auto, frame, untangle or polish, got "sideways"'),
                ({"max_iter": 2.5}, 'option --max-iter: expected an integer, got "2.5"')]:
            with self.assertRaises(ValueError) as ctx:
                hexframe_gmsh.optimize(**kwargs)
            self.assertEqual(str(ctx.exception), message)
        self.assertEqual(list(gmsh.model.mesh.getNodes()[1]), list(before))

    def test_options_from_the_registry(self):
        listed = hexframe_gmsh.options()
        names = [o["keyword"] for o in listed]
        for keyword in ("alpha", "time_limit", "feature_angle", "min_edge_ratio", "polish_release"):
            self.assertIn(keyword, names)
        alpha = next(o for o in listed if o["name"] == "alpha")
        self.assertEqual((alpha["default"], alpha["min"], alpha["max"]), (100, 0, None))
        # Every option is taken as a keyword at its default, and the
        # deprecated spellings still work.
        box_minus_cylinder(0.6)
        defaults = {o["keyword"]: o["default"] for o in listed}
        report = hexframe_gmsh.optimize(**defaults)
        self.assertGreater(report["hexes"], 0)
        report = hexframe_gmsh.optimize(method="polish", polish_max_iter=2, time_limit_s=100,
                                        feature_angle_deg=35)
        self.assertGreater(report["hexes"], 0)

    def test_error_leaves_gmsh_usable(self):
        gmsh.model.add("no_mesh")
        gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
        gmsh.model.occ.synchronize()
        with self.assertRaises(hexframe_gmsh.HexframeError) as ctx:
            hexframe_gmsh.optimize()
        self.assertIn("no 8-node hexahedra", str(ctx.exception))
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.6)
        gmsh.model.mesh.generate(3)
        report = hexframe_gmsh.optimize(method="polish", polish_max_iter=5)
        self.assertGreater(report["hexes"], 0)
        self.assertTrue(math.isfinite(report["output"]["min_sj"]))

    def test_readme_quotes_the_example(self):
        root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "gmsh_plugin")
        with open(os.path.join(root, "README.md")) as f:
            readme = f.read()
        with open(os.path.join(root, "examples", "optimize_in_place.py")) as f:
            example = f.read()
        self.assertIn("```python\n" + example + "```", readme)

    def test_version(self):
        self.assertRegex(hexframe_gmsh.version(), r"^\d+\.\d+\.\d+$")


if __name__ == "__main__":
    sys.exit(0 if unittest.main(exit=False, verbosity=2).result.wasSuccessful() else 1)
