#!/usr/bin/python3
"""Checks hexframe against the published edge-cone outputs (Livesu et al. 2015).

For each of the six *_in.mesh / *_out.mesh pairs in a directory (default:
../shared/data/hex next to the repository), this script runs
`hexframe optimize IN -o OUT --report R.json` with default options and
`hexframe quality --json` on the published *_out.mesh, prints one row per
mesh and exits 1 when

  - an output has an inverted hex (SJ <= 0) or kept its tangled input, or
  - an output has a hex whose edge ratio (shortest/longest edge) is below
    min(the input's lowest, RATIO_BOUND), or a collapsed hex (ratio < 1e-3)
    the input did not have: the scaled Jacobian cannot see a collapsing
    edge, and a minimum bought with one does not count, or
  - its min SJ is not above the published output's, unless the mesh is in
    KNOWN_SHORTFALLS (then the row says "not met (known)" and only validity
    is required; a known shortfall that is met again is reported, so the
    entry can be removed), or
  - its mean SJ is below the published output's (issue 17: the minimum is
    secured first, then the mean is raised).

So a change that loses one of the targets BENCHMARKS.md reports as met, or
makes any of the six invalid again, fails CI instead of waiting for the
next benchmark run (dragon_in went back to its 84 inverted hexes in the
second session that way, unnoticed until the third). Exit 2 on bad usage
or a missing mesh. Cost: about a minute (dragon_in is most of it).

  scripts/edge_cone_check.py [DIR] [--cli build/bin/hexframe]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
RATIO_BOUND = 0.05
NAMES = ["block", "block_stresstest", "bunny", "cap", "dragon", "hanger_stresstest"]
# name -> why hexframe's min SJ is below edge-cone's there (validity is still required).
KNOWN_SHORTFALLS = {
    # dragon was here from the third session (min SJ 0.088 against 0.102) until polish's
    # release rounds went from 4 to 32 in the fourth (0.312).
}


def run_json(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 3):
        raise RuntimeError("%s: exit %d: %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return p


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", nargs="?", default=os.path.join(ROOT, "..", "shared", "data", "hex"))
    ap.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "hexframe"))
    args = ap.parse_args(argv)
    if not os.access(args.cli, os.X_OK):
        print("edge_cone_check: %s: not an executable (build it first)" % args.cli, file=sys.stderr)
        return 2
    failures = []
    print("| mesh | input min SJ / inv. / edge ratio | hexframe min / mean SJ / inv. / edge ratio |"
          " edge-cone min / mean SJ / edge ratio | target |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name in NAMES:
            src = os.path.join(args.dir, name + "_in.mesh")
            ref = os.path.join(args.dir, name + "_out.mesh")
            for path in (src, ref):
                if not os.path.isfile(path):
                    print("edge_cone_check: %s: missing" % path, file=sys.stderr)
                    return 2
            out = os.path.join(tmp, name + ".mesh")
            rep = os.path.join(tmp, name + ".json")
            run_json([args.cli, "optimize", src, "-o", out, "--report", rep, "--quiet"])
            with open(rep) as f:
                report = json.load(f)
            published = json.loads(run_json([args.cli, "quality", "--json", ref]).stdout)
            got, inp = report["output"], report["input"]
            valid = got["inverted"] == 0
            beats = got["min_sj"] > published["min_sj"]
            mean_ok = got["avg_sj"] >= published["avg_sj"]
            known = KNOWN_SHORTFALLS.get(name)
            bound = min(inp["min_edge_ratio"], RATIO_BOUND)
            if got["min_edge_ratio"] < bound or got["collapsed"] > inp["collapsed"]:
                verdict = "FAILED: edge ratio %.3g below %.3g (%d collapsed)" % (
                    got["min_edge_ratio"], bound, got["collapsed"])
                failures.append(name)
            elif not valid:
                verdict = "FAILED: %d inverted remain%s" % (got["inverted"],
                                                            " (kept the input)" if report["kept_input"] else "")
                failures.append(name)
            elif beats and not mean_ok:
                verdict = "FAILED: mean SJ %.3f below edge-cone's %.3f" % (got["avg_sj"], published["avg_sj"])
                failures.append(name)
            elif beats:
                verdict = "met" + (" (listed as a known shortfall: remove it)" if known else "")
            elif known:
                verdict = "not met (known: %s)" % known
            else:
                verdict = "FAILED: not above edge-cone"
                failures.append(name)
            print("| %s | %.3f / %d / %.3f | %.3f / %.3f / %d / %.3f | %.3f / %.3f / %.3f | %s |" % (
                name, inp["min_sj"], inp["inverted"], inp["min_edge_ratio"], got["min_sj"],
                got["avg_sj"], got["inverted"], got["min_edge_ratio"], published["min_sj"],
                published["avg_sj"], published["min_edge_ratio"], verdict), flush=True)
    if failures:
        print("edge_cone_check: failed on %s" % ", ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
