"""The hexframe Python package (python/hexframe) on numpy arrays and meshio
meshes: optimize, quality, read/write, optimize_mesh, option and array
errors. Run by ctest (python_hexframe_module) with PYTHONPATH=<build>/python
and /usr/bin/python3 -m pytest."""
import json
import os
import subprocess

import meshio
import numpy as np
import pytest

import hexframe

BUILD_BIN = os.path.join(os.environ.get("PYTHONPATH", "build/python").split(os.pathsep)[0],
                         "..", "bin")


def grid(k, shake=0.0, seed=1):
    """A k x k x k grid of unit hexes; interior vertices moved by up to
    `shake` per coordinate."""
    n = k + 1
    idx = lambda i, j, l: i + n * (j + n * l)
    pts = np.array([(i, j, l) for l in range(n) for j in range(n) for i in range(n)], float)
    hexes = np.array([[idx(i, j, l), idx(i + 1, j, l), idx(i + 1, j + 1, l), idx(i, j + 1, l),
                       idx(i, j, l + 1), idx(i + 1, j, l + 1), idx(i + 1, j + 1, l + 1),
                       idx(i, j + 1, l + 1)]
                      for l in range(k) for j in range(k) for i in range(k)], np.int64)
    interior = ((pts > 0) & (pts < k)).all(axis=1)
    rng = np.random.default_rng(seed)
    pts[interior] += rng.uniform(-shake, shake, (interior.sum(), 3))
    return pts, hexes


def test_optimize_improves_and_leaves_input_alone():
    pts, hexes = grid(4, shake=0.45)
    before = pts.copy()
    new, report = hexframe.optimize(pts, hexes, max_iter=20)
    assert np.array_equal(pts, before)
    assert new.shape == pts.shape and new.dtype == np.float64
    assert report["hexes"] == 64 and report["vertices"] == 125
    assert report["output"]["min_sj"] > report["input"]["min_sj"]
    assert not np.array_equal(new, pts)
    # The report's figures are those of the returned points.
    assert hexframe.quality(new, hexes)["min_sj"] == pytest.approx(report["output"]["min_sj"],
                                                                   abs=1e-12)
    assert hexframe.quality(pts, hexes)["min_sj"] == pytest.approx(report["input"]["min_sj"],
                                                                   abs=1e-12)


def test_same_result_for_any_thread_count():
    pts, hexes = grid(4, shake=0.45, seed=3)
    a, _ = hexframe.optimize(pts, hexes, threads=1)
    b, _ = hexframe.optimize(pts, hexes, threads=2)
    assert np.array_equal(a, b)


def test_options_reach_the_core():
    pts, hexes = grid(3, shake=0.4)
    # boundary="fixed": no boundary vertex moves.
    new, _ = hexframe.optimize(pts, hexes, boundary="fixed")
    on_boundary = ((pts == 0) | (pts == 3)).any(axis=1)
    assert np.array_equal(new[on_boundary], pts[on_boundary])
    assert not np.array_equal(new[~on_boundary], pts[~on_boundary])
    # locked: that vertex stays.
    v = int(np.flatnonzero(~on_boundary)[0])
    locked = np.zeros(len(pts), bool)
    locked[v] = True
    new, _ = hexframe.optimize(pts, hexes, locked=locked)
    assert np.array_equal(new[v], pts[v])
    # Booleans and deprecated aliases are accepted.
    hexframe.optimize(pts, hexes, polish_release=False, time_limit_s=60.0)


def test_unknown_option_is_a_type_error_naming_it():
    pts, hexes = grid(2)
    with pytest.raises(TypeError, match="time_limt.*time_limit"):
        hexframe.optimize(pts, hexes, time_limt=3)


@pytest.mark.parametrize("key,value,text", [
    ("time_limit", -1, "out of range"),
    ("alpha", "big", "expected a number"),
    ("max_iter", 2.5, "expected an integer"),
    ("method", "fast", "expected auto, frame, untangle or polish"),
    ("polish_release", "maybe", "expected true or false"),
])
def test_bad_option_value_is_a_value_error(key, value, text):
    pts, hexes = grid(2)
    with pytest.raises(ValueError, match=text):
        hexframe.optimize(pts, hexes, **{key: value})


def test_bad_arrays():
    pts, hexes = grid(2)
    with pytest.raises(ValueError, match=r"points must have shape \(n, 3\)"):
        hexframe.optimize(pts[:, :2], hexes)
    with pytest.raises(ValueError, match=r"hexes must have shape \(m, 8\)"):
        hexframe.optimize(pts, hexes[:, :7])
    with pytest.raises(ValueError, match="integer array"):
        hexframe.optimize(pts, hexes.astype(float))
    bad = hexes.copy()
    bad[3, 5] = len(pts)
    with pytest.raises(ValueError, match=r"hexes\[3\].*out of range \[0, 27\)"):
        hexframe.optimize(pts, bad)
    bad[3, 5] = -1
    with pytest.raises(ValueError, match=r"hexes\[3\].*out of range"):
        hexframe.quality(pts, bad)
    nan = pts.copy()
    nan[7, 1] = np.nan
    with pytest.raises(ValueError, match=r"points\[7\] is not finite"):
        hexframe.optimize(nan, hexes)
    with pytest.raises(ValueError, match="no hexahedra"):
        hexframe.optimize(pts, np.zeros((0, 8), int))
    # The core's own checks arrive as hexframe.Error, a ValueError.
    rep = hexes.copy()
    rep[0, 1] = rep[0, 0]
    with pytest.raises(hexframe.Error):
        hexframe.optimize(pts, rep)
    assert issubclass(hexframe.Error, ValueError)


@pytest.mark.parametrize("ext", ["vtk", "mesh", "msh"])
def test_write_read_round_trip(tmp_path, ext):
    pts, hexes = grid(2, shake=0.2)
    path = tmp_path / ("m." + ext)
    hexframe.write(path, pts, hexes)
    p2, h2 = hexframe.read(path)
    assert np.array_equal(h2, hexes)
    assert np.allclose(p2, pts, rtol=0, atol=1e-12)


def test_quality_matches_the_cli(tmp_path):
    cli = os.path.join(BUILD_BIN, "hexframe")
    if not os.path.exists(cli):
        pytest.skip("no CLI next to the module")
    pts, hexes = grid(3, shake=0.45)
    path = tmp_path / "m.vtk"
    hexframe.write(path, pts, hexes)
    out = subprocess.run([cli, "quality", "--json", str(path)], check=True,
                         capture_output=True, text=True).stdout
    assert hexframe.quality(*hexframe.read(path)) == json.loads(out)


def test_bad_file_names_the_file(tmp_path):
    path = tmp_path / "broken.vtk"
    path.write_text("# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 dou")
    with pytest.raises(hexframe.Error, match="broken.vtk"):
        hexframe.read(path)
    with pytest.raises(FileNotFoundError):
        hexframe.read(tmp_path / "absent.vtk")


def test_optimize_mesh_keeps_everything_but_the_points():
    pts, hexes = grid(3, shake=0.45)
    quads = hexes[:2, :4].copy()
    mesh = meshio.Mesh(pts.copy(), [("quad", quads), ("hexahedron", hexes)],
                       point_data={"temp": np.arange(len(pts), dtype=float)},
                       cell_data={"id": [np.array([7, 8]), np.arange(len(hexes))]},
                       point_sets={"corner": np.array([0])})
    out, report = hexframe.optimize_mesh(mesh, return_report=True, max_iter=10)
    assert isinstance(out, meshio.Mesh) and out is not mesh
    expected, _ = hexframe.optimize(pts, hexes, max_iter=10)
    assert np.array_equal(out.points, expected)
    assert np.array_equal(mesh.points, pts)
    assert [b.type for b in out.cells] == ["quad", "hexahedron"]
    assert np.array_equal(out.cells[1].data, hexes) and np.array_equal(out.cells[0].data, quads)
    assert np.array_equal(out.point_data["temp"], mesh.point_data["temp"])
    assert np.array_equal(out.cell_data["id"][0], [7, 8])
    assert np.array_equal(out.point_sets["corner"], [0])
    assert report["output"]["min_sj"] > report["input"]["min_sj"]
    assert isinstance(hexframe.optimize_mesh(mesh), meshio.Mesh)


def test_optimize_mesh_locks_nodes_of_other_solids():
    pts, hexes = grid(3, shake=0.45)
    interior = int(np.flatnonzero(((pts > 0) & (pts < 3)).all(axis=1))[0])
    tet = np.array([[interior, 0, 1, 4]])
    mesh = meshio.Mesh(pts, [("hexahedron", hexes), ("tetra", tet)])
    out = hexframe.optimize_mesh(mesh)
    assert np.array_equal(out.points[interior], pts[interior])
    with pytest.raises(ValueError, match="no hexahedron"):
        hexframe.optimize_mesh(meshio.Mesh(pts, [("tetra", tet)]))


def test_option_registry_is_visible():
    keywords = {o["keyword"] for o in hexframe.options()}
    assert {"time_limit", "max_iter", "boundary", "method"} <= keywords
    assert hexframe.__version__.count(".") == 2


def test_readme_example_runs(tmp_path, monkeypatch):
    readme = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")
    text = open(readme, encoding="utf-8").read()
    section = text[text.index("\n## Python\n"):]
    code = section[section.index("```python\n") + 10:section.index("```\n", section.index("```python"))]
    pts, hexes = grid(3)
    monkeypatch.chdir(tmp_path)
    hexframe.write("part.vtk", pts, hexes)
    meshio.write("part.vtu", meshio.Mesh(pts, [("hexahedron", hexes)]))
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["report"]["output"]["min_sj"] > namespace["report"]["input"]["min_sj"]
    assert np.array_equal(hexframe.read("part_fixed.vtk")[0], namespace["new_points"])
    assert isinstance(namespace["mesh"], meshio.Mesh)
