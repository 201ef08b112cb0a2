"""Copy the CAD parts of bench/cad/manifest.json into bench/cad/parts/.

Each part comes from its recorded source and is checked against its sha256:
- "debian": a file of an installed Debian package (apt-get install gmsh-doc);
- "github": REPOSITORY at COMMIT, PATH. Read from a local mirror when one is
  given (--mirror DIR, holding OWNER+NAME/repo as bare git repositories: the
  figures in docs/BENCHMARKS.md were made that way, with
  `git --git-dir=DIR/live-clones+gmsh/repo show COMMIT:PATH`), else downloaded
  from raw.githubusercontent.com at that commit.
Files already present with the right sha256 are kept. Exit 1 when a part
cannot be obtained or does not match. The parts directory is git-ignored:
no CAD file belongs in the repository.

usage: /usr/bin/python3 bench/cad/fetch_parts.py [--mirror DIR] [--only NAME,...]
"""
import argparse
import gzip
import hashlib
import json
import os
import subprocess
import sys
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
PARTS = os.path.join(HERE, "parts")


def load_manifest():
    with open(os.path.join(HERE, "manifest.json")) as f:
        return json.load(f)["parts"]


def raw_bytes(src, mirror):
    if src["kind"] == "debian":
        if not os.path.exists(src["path"]):
            raise RuntimeError("%s not found: apt-get install %s" % (src["path"], src["package"]))
        with open(src["path"], "rb") as f:
            return f.read()
    if src["kind"] != "github":
        raise RuntimeError("unknown source kind " + src["kind"])
    if mirror:
        git_dir = os.path.join(mirror, src["repository"].replace("/", "+"), "repo")
        if os.path.isdir(git_dir):
            return subprocess.run(["git", "--git-dir", git_dir, "show",
                                   "%s:%s" % (src["commit"], src["path"])],
                                  check=True, capture_output=True).stdout
    url = "https://raw.githubusercontent.com/%s/%s/%s" % (src["repository"], src["commit"], src["path"])
    with urllib.request.urlopen(url, timeout=60) as r:
        return r.read()


def fetch(part, mirror):
    dest = os.path.join(PARTS, part["file"])
    if os.path.exists(dest):
        with open(dest, "rb") as f:
            if hashlib.sha256(f.read()).hexdigest() == part["sha256"]:
                return dest, "present"
    data = raw_bytes(part["source"], mirror)
    if part["source"].get("gzip"):
        data = gzip.decompress(data)
    digest = hashlib.sha256(data).hexdigest()
    if digest != part["sha256"]:
        raise RuntimeError("%s: sha256 %s, manifest says %s" % (part["name"], digest, part["sha256"]))
    os.makedirs(PARTS, exist_ok=True)
    with open(dest, "wb") as f:
        f.write(data)
    return dest, "copied"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mirror", default="", help="directory of local bare git mirrors")
    ap.add_argument("--only", default="", help="comma-separated part names")
    a = ap.parse_args()
    only = set(filter(None, a.only.split(",")))
    failed = 0
    for part in load_manifest():
        if only and part["name"] not in only:
            continue
        try:
            dest, how = fetch(part, a.mirror)
            print("%-12s %s (%s)" % (part["name"], os.path.relpath(dest), how))
        except Exception as e:  # one line per part, keep going
            print("%-12s FAILED: %s" % (part["name"], e), file=sys.stderr)
            failed += 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
