"""All-hex Gmsh meshes of a flange at several sizes, for bench/scale_bench.py.

The part: an OpenCASCADE flange (D100 x 12 disk, D44 hub 18 high with an R4
root fillet, D24 bore, six D10 bolt holes on a D72 circle). Each mesh is made
by Gmsh's subdivision (Mesh.SubdivisionAlgorithm=2: tetrahedra split into
hexahedra) at a maximum mesh size chosen for a target hex count, and written
as binary MSH 4.1 into bench/work/flange_<label>.msh.

Per mesh, in this process, it records in bench/work/scale_meshes.json:
  generate_s      wall time of gmsh.model.mesh.generate(3) (Gmsh's own
                  generation time of the mesh; CAD construction excluded),
  generate_cpu_s  the process CPU time (user+sys) over the same call,
  write_s         time of gmsh.write (binary MSH 4.1),
and, unless --no-relocate, Gmsh's best built-in hex optimizer in 4.8.4 run on
the same in-memory model right after the write:
  relocate_s / relocate_cpu_s   gmsh.model.mesh.optimize("Relocate3D", False, 5),
  relocate_path                 its result, bench/work/flange_<label>_relocate3d.msh.

    /usr/bin/python3 bench/make_scale_meshes.py [--sizes 100k=2.75,300k=1.9,1M=1.27]
        [--only 100k,300k] [--no-relocate] [--relocate-max-hexes N] [--time-only N]

--time-only N: no files; each size's mesh is generated N times in memory and
generate_s / generate_cpu_s become the median run (all N kept in
generate_runs_s), after checking that the hex count is the stored one. So
Gmsh's time can be taken again in the same session as hexframe's runs
(bench/scale_bench.py --refresh-gmsh then picks it up).

Sizes are label=mesh_size pairs. Cost: Gmsh's meshing time (about 10-40 s for
1M hexes on this machine) plus Relocate3D (several times that).
"""
import argparse
import json
import os
import resource
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
WORK = os.path.join(HERE, "work")

import gmsh  # noqa: E402  (Debian's python3-gmsh: run with /usr/bin/python3)

sys.path.insert(0, HERE)
from cad_parts import build_flange  # noqa: E402,F401  (also imported from here by wasm_bench.mjs)

# Mesh sizes (Mesh.MeshSizeMax) measured to give about 100k, 300k and 1M hexes.
DEFAULT_SIZES = "100k=2.75,300k=1.9,1M=1.27"


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def count_hexes():
    types, tags, _ = gmsh.model.mesh.getElements(3)
    return sum(len(t) for ty, t in zip(types, tags) if ty == 5)


def generate_flange(label, size):
    """A new model with the flange meshed at `size`; returns generate(3)'s wall and CPU seconds."""
    gmsh.model.add("flange_" + label)
    build_flange()
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    t0, c0 = time.time(), cpu_seconds()
    gmsh.model.mesh.generate(3)
    return time.time() - t0, cpu_seconds() - c0


def make_one(label, size, relocate, relocate_max_hexes):
    wall, cpu = generate_flange(label, size)
    rec = {"label": label, "mesh_size": size, "generate_s": wall, "generate_cpu_s": cpu}
    rec["hexes"] = count_hexes()
    rec["nodes"] = len(gmsh.model.mesh.getNodes()[0])
    path = os.path.join(WORK, "flange_%s.msh" % label)
    t0 = time.time()
    gmsh.write(path + ".tmp.msh")  # then renamed: a reader never sees a partial file
    rec["write_s"] = time.time() - t0
    os.replace(path + ".tmp.msh", path)
    rec["path"] = os.path.relpath(path, HERE)
    print("%s: size %g, %d hexes, generate %.2f s (cpu %.2f s), write %.2f s" % (
        label, size, rec["hexes"], rec["generate_s"], rec["generate_cpu_s"], rec["write_s"]), flush=True)
    if relocate and relocate_max_hexes > 0 and rec["hexes"] > relocate_max_hexes:
        print("%s: Relocate3D skipped (more than %d hexes)" % (label, relocate_max_hexes), flush=True)
        relocate = False
    if relocate:
        t0, c0 = time.time(), cpu_seconds()
        gmsh.model.mesh.optimize("Relocate3D", False, 5)
        rec["relocate_s"] = time.time() - t0
        rec["relocate_cpu_s"] = cpu_seconds() - c0
        rpath = os.path.join(WORK, "flange_%s_relocate3d.msh" % label)
        gmsh.write(rpath + ".tmp.msh")
        os.replace(rpath + ".tmp.msh", rpath)
        rec["relocate_path"] = os.path.relpath(rpath, HERE)
        print("%s: Relocate3D %.2f s (cpu %.2f s)" % (label, rec["relocate_s"], rec["relocate_cpu_s"]),
              flush=True)
    gmsh.model.remove()
    return rec


def time_generate(label, size, repeats, rec):
    """Gmsh's generation time of an existing record's mesh, again: the median of `repeats` runs."""
    runs = []
    for _ in range(repeats):
        runs.append(generate_flange(label, size))
        n = count_hexes()
        gmsh.model.remove()
        if n != rec["hexes"]:
            raise RuntimeError("%s: generated %d hexes, the stored mesh has %d" % (label, n, rec["hexes"]))
        print("%s: generate %.2f s (cpu %.2f s)" % (label, runs[-1][0], runs[-1][1]), flush=True)
    runs.sort()
    rec["generate_s"], rec["generate_cpu_s"] = runs[len(runs) // 2]
    rec["generate_runs_s"] = [w for w, _ in runs]
    rec["timed_at"] = time.strftime("%Y-%m-%d %H:%M:%S")
    rec["timed_loadavg_1min"] = os.getloadavg()[0]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default=DEFAULT_SIZES, help="label=mesh_size,...")
    ap.add_argument("--only", default="", help="labels to make (default all)")
    ap.add_argument("--no-relocate", action="store_true", help="skip Relocate3D")
    ap.add_argument("--relocate-max-hexes", type=int, default=0,
                    help="skip Relocate3D above this many hexes (0: no limit)")
    ap.add_argument("--time-only", type=int, default=0, metavar="N",
                    help="only time generate(3) N times per stored size (median kept); no files")
    args = ap.parse_args(argv)
    sizes = [(k, float(v)) for k, v in (s.split("=") for s in args.sizes.split(","))]
    only = set(filter(None, args.only.split(",")))
    os.makedirs(WORK, exist_ok=True)
    db_path = os.path.join(WORK, "scale_meshes.json")
    db = {}
    if os.path.exists(db_path):
        with open(db_path) as f:
            db = json.load(f)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.AbortOnError", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 1)
        for label, size in sizes:
            if only and label not in only:
                continue
            if args.time_only > 0:
                if label not in db:
                    raise RuntimeError("%s: no stored mesh to time; make it first" % label)
                time_generate(label, db[label]["mesh_size"], args.time_only, db[label])
            else:
                rec = make_one(label, size, not args.no_relocate, args.relocate_max_hexes)
                rec["generated_at"] = time.strftime("%Y-%m-%d %H:%M:%S")
                rec["loadavg_1min"] = os.getloadavg()[0]
                db[label] = rec
            with open(db_path, "w") as f:
                json.dump(db, f, indent=1)
    finally:
        gmsh.finalize()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
