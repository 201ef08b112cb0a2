"""The OpenCASCADE parts the benchmarks mesh, built in the current Gmsh model.

build_block: a 2 x 1 x 1 block minus a D0.5 cylinder.
build_bracket: the README demo's part (gmsh_plugin/examples/demo_part.py):
  a plate with R8 corners and 4 holes, a boss with a bore and an R3 root fillet.
build_flange: a D100 flange with a hub (R4 root fillet, a torus), a D24 bore
  and six D10 bolt holes.
Each ends with occ.synchronize(); none meshes. Run with /usr/bin/python3
(Debian's python3-gmsh).
"""
import math
import os
import sys

import gmsh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def build_block():
    occ = gmsh.model.occ
    box = occ.addBox(0, 0, 0, 2, 1, 1)
    cyl = occ.addCylinder(1, 0.5, -0.5, 0, 0, 2, 0.25)
    occ.cut([(3, box)], [(3, cyl)])
    occ.synchronize()


def build_bracket():
    sys.path.insert(0, os.path.join(ROOT, "gmsh_plugin", "examples"))
    import demo_part
    demo_part.build_part()


def build_flange():
    occ = gmsh.model.occ
    disk = occ.addCylinder(0, 0, 0, 0, 0, 12, 50)
    hub = occ.addCylinder(0, 0, 12, 0, 0, 18, 22)
    body, _ = occ.fuse([(3, disk)], [(3, hub)])
    occ.synchronize()
    # The circle where the hub meets the disk's top face gets the root fillet.
    root = []
    for dim, tag in gmsh.model.getEntities(1):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if abs(z0 - 12) < 1e-6 and abs(z1 - 12) < 1e-6 and 40 < x1 - x0 < 50:
            root.append(tag)
    vol = body[0][1]
    if root:
        vol = occ.fillet([vol], root, [4.0])[0][1]
    tools = [(3, occ.addCylinder(0, 0, -1, 0, 0, 32, 12))]
    for k in range(6):
        a = 2 * math.pi * k / 6
        tools.append((3, occ.addCylinder(36 * math.cos(a), 36 * math.sin(a), -1, 0, 0, 14, 5)))
    occ.cut([(3, vol)], tools)
    occ.synchronize()
