#!/usr/bin/python3
"""Cross-check hexframe's scaled Jacobian against VTK's Verdict (vtkMeshQuality).

For every .msh, .mesh and .vtk file in a directory (default: ../shared/data/hex
next to the repository), this script

  1. reads the hexahedra with a reader independent of hexframe's C++ code:
     .vtk  -> VTK's own vtkUnstructuredGridReader for the cells; the POINTS
              block is re-parsed as doubles here, because VTK stores "float"
              points in single precision and that alone would change SJ by
              ~1e-7;
     .msh  -> meshio (ASCII or binary), or a small ASCII MSH 2.2/4.1 reader
              below when meshio is not installed;
     .mesh -> a small MEDIT reader below (meshio refuses the "Quads" keyword);
  2. computes each hex's scaled Jacobian with vtkMeshQuality
     (SetHexQualityMeasureToScaledJacobian: Verdict's hex measure, minimum
     over the 8 corner frames and the centre frame);
  3. maps Verdict's value for a degenerate hex (VERDICT_DBL_MAX = 1e30; any
     value > 1.5 is taken as that, since a perfect box may give
     1.0000000000000002) to -1, which is hexframe's convention: a collapsed
     hex is the worst element, not a perfect one;
  4. runs `hexframe quality --json FILE` and compares hexes and vertices
     exactly, min_sj and avg_sj to --tol (default 1e-9, absolute), and
     max_condition to VTK's largest hex condition number (relative --tol;
     both infinite when a hex has an inverted frame) and min_edge_ratio to
     a numpy computation (absolute --tol);
  5. prints one table row per file and exits 1 if any file mismatches or
     fails (2 on bad usage). The inverted counts (SJ <= 0) of both sides are
     printed for information; a difference there (values within rounding of
     exactly 0, e.g. the flat corners of Tic-tac-toe.mesh) is marked with '*'
     but is not a failure.

Run with /usr/bin/python3 (it sees Debian's python3-vtk9 and python3-meshio).
  scripts/verdict_crosscheck.py [DIR or FILES...] [--cli build/bin/hexframe]
                                [--tol 1e-9] [--no-cli]
--no-cli computes the VTK side alone (useful while the CLI is not built).
"""

import argparse
import json
import os
import re
import subprocess
import sys

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON, vtkCellArray, vtkUnstructuredGrid
from vtkmodules.vtkFiltersVerdict import vtkMeshQuality
from vtkmodules.vtkIOLegacy import vtkUnstructuredGridReader

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTENSIONS = (".msh", ".mesh", ".vtk")


class ReadError(Exception):
    pass


# --- independent readers: each returns (points (n,3) float64, hexes (m,8) 0-based)


def read_medit(path):
    with open(path, "rb") as f:
        text = f.read().decode("latin-1")
    text = re.sub(r"#[^\n]*", " ", text)
    tok = text.split()
    i, points, hexes = 0, None, []
    numeric = re.compile(r"^[-+.0-9]")
    while i < len(tok):
        kw = tok[i].lower()
        i += 1
        if kw == "end":
            break
        if kw in ("meshversionformatted", "dimension"):
            i += 1
        elif kw == "vertices":
            n = int(tok[i])
            i += 1
            points = np.array(tok[i:i + 4 * n], dtype=np.float64).reshape(n, 4)[:, :3]
            i += 4 * n
        elif kw in ("hexahedra", "hexaedra"):
            n = int(tok[i])
            i += 1
            hexes.append(np.array(tok[i:i + 9 * n], dtype=np.int64).reshape(n, 9)[:, :8] - 1)
            i += 9 * n
        else:
            while i < len(tok) and numeric.match(tok[i]):
                i += 1
    if points is None or not hexes:
        raise ReadError("no Vertices or no Hexahedra")
    return points, np.concatenate(hexes)


def read_vtk(path):
    reader = vtkUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if grid is None or grid.GetNumberOfPoints() == 0:
        raise ReadError("VTK could not read it")
    types = vtk_to_numpy(grid.GetCellTypesArray())
    cells = grid.GetCells()
    offsets = vtk_to_numpy(cells.GetOffsetsArray())
    conn = vtk_to_numpy(cells.GetConnectivityArray())
    hex_ids = np.nonzero(types == VTK_HEXAHEDRON)[0]
    hexes = np.stack([conn[offsets[c]:offsets[c] + 8] for c in hex_ids]) if len(hex_ids) else \
        np.zeros((0, 8), dtype=np.int64)
    # The coordinates as doubles, straight from the text after POINTS n type.
    with open(path, "rb") as f:
        data = f.read().decode("latin-1")
    m = re.search(r"^[ \t]*POINTS[ \t]+(\d+)[ \t]+\S+", data, re.IGNORECASE | re.MULTILINE)
    if not m:
        raise ReadError("no POINTS line")
    n = int(m.group(1))
    tok = data[m.end():].split(None, 3 * n)[:3 * n]
    points = np.array(tok, dtype=np.float64).reshape(n, 3)
    vtk_points = vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64)
    if n != grid.GetNumberOfPoints() or not np.allclose(points, vtk_points, rtol=1e-6, atol=1e-30):
        raise ReadError("POINTS re-parse disagrees with VTK's reader")
    return points, hexes


def read_msh(path):
    try:
        import meshio  # noqa: F401
    except ImportError:
        return read_msh_ascii(path)
    import contextlib
    import io
    import meshio
    with contextlib.redirect_stdout(io.StringIO()):  # meshio prints blank lines
        mesh = meshio.read(path)
    blocks = [c.data for c in mesh.cells if c.type == "hexahedron"]
    if not blocks:
        raise ReadError("no 8-node hexahedra")
    return np.asarray(mesh.points, dtype=np.float64)[:, :3], np.concatenate(blocks)


def read_msh_ascii(path):
    """ASCII MSH 2.2 and 4.1, nodes and type-5 elements only (used without meshio)."""
    with open(path, "rb") as f:
        lines = f.read().decode("latin-1").splitlines()
    it = iter(lines)
    version, tag_of, coords, hexes_tags = None, {}, [], []
    for line in it:
        s = line.strip()
        if s == "$MeshFormat":
            head = next(it).split()
            version, binary = head[0], head[1]
            if binary != "0":
                raise ReadError("binary MSH needs meshio")
        elif s == "$Nodes" and version.startswith("2"):
            for _ in range(int(next(it))):
                t, x, y, z = next(it).split()[:4]
                tag_of[int(t)] = len(coords)
                coords.append((float(x), float(y), float(z)))
        elif s == "$Nodes":
            nblocks = int(next(it).split()[0])
            for _ in range(nblocks):
                _, _, param, n = (int(v) for v in next(it).split())
                tags = [int(next(it)) for _ in range(n)]
                for t in tags:
                    v = next(it).split()
                    tag_of[t] = len(coords)
                    coords.append((float(v[0]), float(v[1]), float(v[2])))
        elif s == "$Elements" and version.startswith("2"):
            for _ in range(int(next(it))):
                v = [int(a) for a in next(it).split()]
                if v[1] == 5:
                    hexes_tags.append(v[3 + v[2]:3 + v[2] + 8])
        elif s == "$Elements":
            nblocks = int(next(it).split()[0])
            for _ in range(nblocks):
                _, _, etype, n = (int(v) for v in next(it).split())
                for _ in range(n):
                    v = [int(a) for a in next(it).split()]
                    if etype == 5:
                        hexes_tags.append(v[1:9])
    if not hexes_tags:
        raise ReadError("no 8-node hexahedra")
    hexes = np.array([[tag_of[t] for t in h] for h in hexes_tags], dtype=np.int64)
    return np.array(coords, dtype=np.float64), hexes


READERS = {".mesh": read_medit, ".vtk": read_vtk, ".msh": read_msh}


# --- Verdict through VTK


def vtk_hex_quality(points, hexes, measure):
    """Per-hex values of one vtkMeshQuality hex measure ("ScaledJacobian",
    "EdgeRatio", "Condition")."""
    grid = vtkUnstructuredGrid()
    vpts = vtkPoints()
    vpts.SetDataTypeToDouble()
    vpts.SetData(numpy_to_vtk(np.ascontiguousarray(points, dtype=np.float64), deep=True))
    grid.SetPoints(vpts)
    m = len(hexes)
    cells = vtkCellArray()
    offsets = numpy_to_vtkIdTypeArray(np.arange(0, 8 * m + 1, 8, dtype=np.int64), deep=True)
    conn = numpy_to_vtkIdTypeArray(np.ascontiguousarray(hexes.reshape(-1), dtype=np.int64),
                                   deep=True)
    cells.SetData(offsets, conn)
    grid.SetCells(VTK_HEXAHEDRON, cells)
    q = vtkMeshQuality()
    q.SetInputData(grid)
    getattr(q, "SetHexQualityMeasureTo" + measure)()
    q.Update()
    return vtk_to_numpy(q.GetOutput().GetCellData().GetArray("Quality")).astype(np.float64)


def vtk_scaled_jacobians(points, hexes):
    sj = vtk_hex_quality(points, hexes, "ScaledJacobian")
    # VERDICT_DBL_MAX (1e30 in VTK's Verdict) flags a zero-length edge or
    # axis. Not "> 1": a perfect box can come out as 1.0000000000000002.
    degenerate = sj > 1.5
    return np.where(degenerate, -1.0, sj), degenerate


HEX_EDGES = ((0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
             (0, 4), (1, 5), (2, 6), (3, 7))


def min_edge_ratio(points, hexes):
    """Lowest shortest/longest edge over the hexes, in numpy. Not VTK's: the
    EdgeRatio of python3-vtk9's Verdict disagrees with its own definition on
    hexes whose vertical edges are the extremes (hanger_stresstest_out)."""
    p = points[hexes]
    lengths = np.stack([np.linalg.norm(p[:, b] - p[:, a], axis=1) for a, b in HEX_EDGES], axis=1)
    hi = lengths.max(axis=1)
    return float(np.where(hi > 0, lengths.min(axis=1) / np.where(hi > 0, hi, 1), 0).min())


def vtk_max_condition(points, hexes):
    """VTK's largest hex condition number; infinity when any hex has a
    frame with det <= 0 (Verdict's 1e30 there)."""
    c = vtk_hex_quality(points, hexes, "Condition")
    return float("inf") if (c > 1e29).any() else float(c.max())


def run_cli(cli, path):
    proc = subprocess.run([cli, "quality", "--json", path], capture_output=True, text=True)
    if proc.returncode != 0:
        msg = (proc.stderr.strip() or proc.stdout.strip()).splitlines()
        raise ReadError("hexframe exit %d: %s" % (proc.returncode, msg[0] if msg else ""))
    return json.loads(proc.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("paths", nargs="*", help="directory or files (default ../shared/data/hex)")
    ap.add_argument("--cli", default=os.path.join(REPO, "build", "bin", "hexframe"))
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--no-cli", action="store_true", help="VTK side only")
    args = ap.parse_args()

    paths = args.paths or [os.path.join(os.path.dirname(REPO), "shared", "data", "hex")]
    files = []
    for p in paths:
        if os.path.isdir(p):
            files += sorted(os.path.join(p, f) for f in os.listdir(p)
                            if os.path.splitext(f)[1].lower() in EXTENSIONS)
        elif os.path.isfile(p):
            files.append(p)
        else:
            print("no such file or directory: %s" % p, file=sys.stderr)
            return 2
    if not files:
        print("no .msh, .mesh or .vtk files found", file=sys.stderr)
        return 2
    if not args.no_cli and not os.access(args.cli, os.X_OK):
        print("hexframe CLI not found at %s (build it, pass --cli, or use --no-cli)" % args.cli,
              file=sys.stderr)
        return 2

    header = "%-40s %7s %8s %21s %21s %9s %9s %4s %s" % (
        "file", "hexes", "verts", "min SJ (VTK)", "mean SJ (VTK)", "d_min", "d_mean", "degn",
        "inverted vtk/hexframe")
    print(header)
    print("-" * len(header))
    failures = 0
    for path in files:
        name = os.path.basename(path)
        try:
            points, hexes = READERS[os.path.splitext(path)[1].lower()](path)
            sj, degenerate = vtk_scaled_jacobians(points, hexes)
            ndegenerate = int(degenerate.sum())
            vmin, vmean = float(sj.min()), float(sj.mean())
            vinv = int((sj <= 0).sum())
            vratio = min_edge_ratio(points, hexes)
            vcond = vtk_max_condition(points, hexes)
        except Exception as e:  # a reader or VTK failed on this file
            print("%-40s FAIL (independent side): %s" % (name, e))
            failures += 1
            continue
        row = "%-40s %7d %8d %21.17f %21.17f" % (name, len(hexes), len(points), vmin, vmean)
        if args.no_cli:
            print(row + " %9s %9s %4d %d/-" % ("-", "-", ndegenerate, vinv))
            continue
        try:
            got = run_cli(args.cli, path)
        except Exception as e:
            print(row + "  FAIL: %s" % e)
            failures += 1
            continue
        problems = []
        if got.get("hexes") != len(hexes):
            problems.append("hexes %s != %d" % (got.get("hexes"), len(hexes)))
        if got.get("vertices") != len(points):
            problems.append("vertices %s != %d" % (got.get("vertices"), len(points)))
        hmin, hmean = got.get("min_sj"), got.get("avg_sj")
        dmin = abs(hmin - vmin) if isinstance(hmin, (int, float)) else float("inf")
        dmean = abs(hmean - vmean) if isinstance(hmean, (int, float)) else float("inf")
        if not dmin <= args.tol:
            problems.append("min_sj %r vs %r" % (hmin, vmin))
        if not dmean <= args.tol:
            problems.append("avg_sj %r vs %r" % (hmean, vmean))
        hratio, hcond = got.get("min_edge_ratio"), got.get("max_condition")
        if not (isinstance(hratio, (int, float)) and abs(hratio - vratio) <= args.tol):
            problems.append("min_edge_ratio %r vs %r" % (hratio, vratio))
        hcond = float("inf") if hcond == 1e30 else hcond  # hexframe's JSON for infinity
        if not (hcond == vcond or abs(hcond - vcond) <= args.tol * max(1.0, vcond)):
            problems.append("max_condition %r vs %r" % (hcond, vcond))
        hinv = got.get("inverted")
        mark = "" if hinv == vinv else " *"
        line = row + " %9.1e %9.1e %4d %d/%s%s" % (dmin, dmean, ndegenerate, vinv, hinv, mark)
        if problems:
            failures += 1
            line += "  MISMATCH: " + "; ".join(problems)
        print(line)

    print("-" * len(header))
    what = "VTK side only" if args.no_cli else "tolerance %g" % args.tol
    print("%d files, %d failed (%s). Degenerate hexes (Verdict's DBL_MAX) count as -1, as in "
          "hexframe." % (len(files), failures, what))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
