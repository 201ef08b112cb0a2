"""hexframe: optimize hexahedral meshes held as numpy arrays or meshio meshes.

    points, report = hexframe.optimize(points, hexes, time_limit=30)

points is an (n, 3) float array, hexes an (m, 8) integer array of 0-based
vertex indices in VTK/Gmsh local order. The functions:

    optimize(points, hexes, *, locked=None, **options) -> (points, report)
    optimize_mesh(meshio_mesh, *, return_report=False, **options) -> meshio.Mesh
    quality(points, hexes) -> dict
    read(path) -> (points, hexes)          .msh, .mesh, .vtk, .vtu, .inp (as the CLI)
    write(path, points, hexes)             the format from the extension

Options are the keywords of `hexframe optimize --help` with "_" for "-"
(time_limit, max_iter, boundary="fixed", ...), checked by the core's option
registry: an unknown keyword raises TypeError naming it and its closest
names, a value out of range or of the wrong type raises ValueError with the
message every hexframe front end gives. A bad array (wrong shape, an index
out of range, a non-finite coordinate, a repeated vertex) raises ValueError.
Errors from the core (unreadable files, non-manifold meshes) are
hexframe.Error, a subclass of ValueError.

The report is the dict of `hexframe optimize --report` (input and output
quality, stages, kept_input, ...). The input arrays are never modified.
"""
import json as _json
import os as _os

import numpy as _np

from . import _core

Error = _core.Error
__version__ = _core.version()
__all__ = ["optimize", "optimize_mesh", "quality", "read", "write", "options", "Error"]


def options():
    """The option registry: a list of dicts (name, keyword, type, default,
    min, max, choices, help, ...), as `hexframe optimize --help` lists them."""
    return _json.loads(_core.options_json())


def _points(points, name="points"):
    try:
        p = _np.array(points, dtype=_np.float64, order="C", copy=True)
    except (TypeError, ValueError) as e:
        raise ValueError("%s: not an array of numbers (%s)" % (name, e)) from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError("%s must have shape (n, 3), got %s" % (name, p.shape))
    bad = ~_np.isfinite(p).all(axis=1)
    if bad.any():
        v = int(_np.flatnonzero(bad)[0])
        raise ValueError("%s[%d] is not finite: %s" % (name, v, p[v].tolist()))
    return p


def _hexes(hexes, npoints):
    h = _np.asarray(hexes)
    if h.dtype.kind not in "iu":
        raise ValueError("hexes must be an integer array, got dtype %s" % h.dtype)
    if h.ndim != 2 or h.shape[1] != 8:
        raise ValueError("hexes must have shape (m, 8), got %s" % (h.shape,))
    if h.shape[0] == 0:
        raise ValueError("hexes is empty: no hexahedra")
    bad = ((h < 0) | (h >= npoints)).any(axis=1)
    if bad.any():
        e = int(_np.flatnonzero(bad)[0])
        raise ValueError("hexes[%d] = %s: vertex index out of range [0, %d)"
                         % (e, h[e].tolist(), npoints))
    return _np.ascontiguousarray(h, dtype=_np.int64)


def _option_text(value):
    # The registry reads every value as text: booleans as true/false, floats
    # in Python's shortest round-trip form, anything else as str().
    if isinstance(value, (bool, _np.bool_)):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _option_pairs(options):
    return [(key, _option_text(value)) for key, value in options.items()]


def optimize(points, hexes, *, locked=None, **options):
    """Optimizes the mesh (points, hexes) and returns (new_points, report).

    points: (n, 3) floats. hexes: (m, 8) integers, 0-based, VTK/Gmsh order.
    locked: optional (n,) booleans, True for vertices that must not move.
    options: the registry's keywords (see the module docstring). Unreferenced
    vertices are returned unchanged. report is a dict."""
    pairs = _option_pairs(options)
    _core.check_options(pairs)  # option errors before array errors
    p = _points(points)
    h = _hexes(hexes, len(p))
    if locked is None:
        l = _np.zeros(0, dtype=_np.uint8)
    else:
        l = _np.asarray(locked)
        if l.shape != (len(p),):
            raise ValueError("locked must have shape (%d,), got %s" % (len(p), l.shape))
        l = _np.ascontiguousarray(l != 0, dtype=_np.uint8)
    new_points, report = _core.optimize(p, h, l, pairs)
    return new_points, _json.loads(report)


def quality(points, hexes):
    """Quality of (points, hexes) as a dict: the fields of
    `hexframe quality --json` (min_sj, mean_sj, inverted, histogram, ...)."""
    p = _points(points)
    return _json.loads(_core.quality(p, _hexes(hexes, len(p))))


def read(path):
    """Reads a mesh file and returns (points, hexes) as numpy arrays: float64
    (n, 3) and int64 (m, 8). Other element kinds in the file are not
    returned. A missing file raises FileNotFoundError, a bad one
    hexframe.Error naming the file and place."""
    path = _os.fspath(path)
    if not _os.path.isfile(path):
        raise FileNotFoundError("%s: no such file" % path)
    return _core.read(path)


def write(path, points, hexes):
    """Writes (points, hexes) to path, the format from its extension; the
    file is written whole or not at all."""
    p = _points(points)
    _core.write(_os.fspath(path), p, _hexes(hexes, len(p)))


# meshio cell types whose nodes hexframe must not move in optimize_mesh:
# nodes shared with other 3D elements (as the file readers lock them).
_SOLID_TYPES = ("tetra", "tetra10", "wedge", "wedge15", "pyramid", "pyramid13",
                "hexahedron20", "hexahedron27")


def optimize_mesh(mesh, *, return_report=False, **options):
    """Optimizes the "hexahedron" blocks of a meshio.Mesh and returns a new
    meshio.Mesh: the same cells, point data, cell data, field data and sets,
    with the hexes' vertices moved. Nodes of other 3D cells stay locked.
    With return_report=True returns (mesh, report)."""
    import meshio

    blocks = [b.data for b in mesh.cells if b.type == "hexahedron"]
    if not blocks:
        raise ValueError("the meshio mesh has no hexahedron cells")
    hexes = _np.concatenate(blocks)
    points = _np.asarray(mesh.points)
    locked = _np.zeros(len(points), dtype=bool)
    for b in mesh.cells:
        if b.type in _SOLID_TYPES:
            locked[_np.asarray(b.data).ravel()] = True
    new_points, report = optimize(points, hexes, locked=locked, **options)
    out = meshio.Mesh(new_points, [meshio.CellBlock(b.type, b.data.copy()) for b in mesh.cells],
                      point_data={k: _np.copy(v) for k, v in mesh.point_data.items()},
                      cell_data={k: [_np.copy(a) for a in v] for k, v in mesh.cell_data.items()},
                      field_data=dict(mesh.field_data),
                      point_sets={k: _np.copy(v) for k, v in mesh.point_sets.items()},
                      cell_sets={k: [_np.copy(a) for a in v] for k, v in mesh.cell_sets.items()})
    return (out, report) if return_report else out
