"""hexframe's main job, end to end, no input needed.

Builds a mechanical part with Gmsh's OpenCASCADE kernel (a plate with filleted
corners, four bolt holes, a boss with a bore and a filleted root), meshes it
all-hex by subdivision (Mesh.SubdivisionAlgorithm=2), optimizes the hexes in
place with hexframe (every boundary node kept on its CAD face or edge),
prints a before/after quality table (Verdict scaled Jacobian) and writes the
.msh.

    PYTHONPATH=build/python /usr/bin/python3 gmsh_plugin/examples/demo_part.py \
        [--size H] [--out part.msh] [hexframe options as --key value]

scripts/demo_gmsh.sh runs it from a build directory.
"""
import argparse
import sys
import time

import gmsh
import hexframe_gmsh


def build_part():
    occ = gmsh.model.occ
    gmsh.model.add("bracket")
    plate = occ.addBox(0, 0, 0, 100, 60, 10)
    occ.synchronize()
    # Fillet the plate's four vertical edges.
    vertical = []
    for dim, tag in gmsh.model.getEntities(1):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if abs(x1 - x0) < 1e-6 and abs(y1 - y0) < 1e-6:
            vertical.append(tag)
    plate_f = occ.fillet([plate], vertical, [8.0])[0][1]
    boss = occ.addCylinder(50, 30, 10, 0, 0, 12, 14)
    body, _ = occ.fuse([(3, plate_f)], [(3, boss)])
    occ.synchronize()
    # Fillet the boss's root (the circle where it meets the plate, z = 10).
    root = []
    for dim, tag in gmsh.model.getEntities(1):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if abs(z0 - 10) < 1e-6 and abs(z1 - 10) < 1e-6 and x1 - x0 > 20 and x1 - x0 < 30:
            root.append(tag)
    vol = body[0][1]
    if root:
        vol = occ.fillet([vol], root, [3.0])[0][1]
    tools = [(3, occ.addCylinder(50, 30, -1, 0, 0, 24, 6))]  # the bore
    for x, y in ((14, 14), (86, 14), (14, 46), (86, 46)):
        tools.append((3, occ.addCylinder(x, y, -1, 0, 0, 12, 4)))
    occ.cut([(3, vol)], tools)
    occ.synchronize()
    volumes = gmsh.model.getEntities(3)
    gmsh.model.addPhysicalGroup(3, [t for _, t in volumes], 1)
    gmsh.model.setPhysicalName(3, 1, "bracket")


def row(name, q):
    return "  %-8s %8.4f %8.4f %9d %8d %8d" % (name, q["min_sj"], q["avg_sj"], q["inverted"],
                                             q["below_0_2"], q["below_0_5"])


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=float, default=8.0, help="Mesh.MeshSizeMax (mm)")
    parser.add_argument("--out", default="bracket.msh", help="output .msh")
    args, rest = parser.parse_known_args(argv)
    options = {}
    if len(rest) % 2:
        parser.error("hexframe options come as --key value pairs")
    for key, value in zip(rest[::2], rest[1::2]):
        if not key.startswith("--"):
            parser.error("unexpected argument %s" % key)
        options[key[2:].replace("-", "_")] = value if not value.replace(".", "", 1).isdigit() else float(value)

    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    build_part()
    nsurf = len(gmsh.model.getEntities(2))
    ncurv = len(gmsh.model.getEntities(1))
    print("bracket: plate 100 x 60 x 10 with R8 corners, 4 holes D8, boss D28 x 12 "
          "with a D12 bore and an R3 root fillet (%d faces, %d edges)" % (nsurf, ncurv))

    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
    gmsh.option.setNumber("Mesh.MeshSizeMax", args.size)
    t0 = time.time()
    gmsh.model.mesh.generate(3)
    t_gen = time.time() - t0
    hexes, _ = gmsh.model.mesh.getElementsByType(5)
    print("meshed by subdivision (size %g): %d hexes in %.2f s" % (args.size, len(hexes), t_gen))

    t0 = time.time()
    report = hexframe_gmsh.optimize(**options)
    t_opt = time.time() - t0

    g = report["gmsh"]
    print("classified by Gmsh: %d corner, %d feature, %d surface, %d interior nodes"
          % (g["corners"], g["features"], g["surfaces"], g["interior"]))
    print("             min SJ  mean SJ  inverted   SJ<0.2   SJ<0.5")
    print(row("before", report["input"]))
    print(row("after", report["output"]))
    for s in report["stages"]:
        note = ("  (" + s["note"] + ")") if s["note"] else ""
        print("  stage %-10s %3d iterations %7.2f s%s" % (s["name"], s["iterations"], s["seconds"], note))
    print("optimized in place in %.2f s (%d nodes moved with setNode, on their CAD entities)"
          % (t_opt, g["nodes_written"]))
    if report["message"]:
        print(report["message"])

    gmsh.write(args.out)
    print("wrote", args.out)
    gmsh.finalize()
    return 0 if report["output"]["inverted"] == 0 else 3


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
