"""The README example: mesh a CAD part all-hex with Gmsh, let hexframe fix
the hexes in place, write the mesh.

Run with Debian's Python (the one that sees python3-gmsh), the build's python
directory on the path:
    PYTHONPATH=build/python /usr/bin/python3 gmsh_plugin/examples/optimize_in_place.py
"""
import os
import tempfile

import gmsh
import hexframe_gmsh

gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)

# A 2 x 1 x 1 block with a hole, OpenCASCADE.
gmsh.model.add("block_with_hole")
block = gmsh.model.occ.addBox(0, 0, 0, 2, 1, 1)
hole = gmsh.model.occ.addCylinder(1, 0.5, -0.5, 0, 0, 2, 0.25)
gmsh.model.occ.cut([(3, block)], [(3, hole)])
gmsh.model.occ.synchronize()
gmsh.model.addPhysicalGroup(3, [1], 1)

# All hexahedra: tets split into hexes.
gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
gmsh.option.setNumber("Mesh.MeshSizeMax", 0.4)
gmsh.model.mesh.generate(3)

# One call: the same in-process model, nodes moved with setNode, every
# boundary node kept on its CAD surface or curve (with its new u, v / t).
report = hexframe_gmsh.optimize(alpha=100, beta=100, max_iter=10)

print("hexes          %d" % report["hexes"])
print("min SJ         %.3f -> %.3f" % (report["input"]["min_sj"], report["output"]["min_sj"]))
print("mean SJ        %.3f -> %.3f" % (report["input"]["avg_sj"], report["output"]["avg_sj"]))
print("inverted       %d -> %d" % (report["input"]["inverted"], report["output"]["inverted"]))
print("nodes written  %d" % report["gmsh"]["nodes_written"])

out = os.path.join(tempfile.gettempdir(), "block_with_hole.msh")
gmsh.write(out)
print("wrote", out)
gmsh.finalize()

# The example doubles as a test (ctest gmsh_readme_example).
assert report["output"]["inverted"] == 0
assert report["output"]["min_sj"] >= report["input"]["min_sj"]
