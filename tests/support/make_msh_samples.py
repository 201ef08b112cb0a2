"""Gmsh-made MSH sample files for the MSH reader and writer tests.

    /usr/bin/python3 make_msh_samples.py OUT_DIR KIND...

Writes OUT_DIR/KIND_VER_MODE.msh for each KIND (box, periodic, partitioned,
order2, hexdom, sparse, view), VER 41, 40 and 22, MODE asc and bin (4.0 in
ASCII only). Each kind exercises one part of the format: physical groups,
periodic links, partitions with ghost cells, second-order elements, a
hex-dominant mesh, sparse node and element tags, and post-processing views.
"""
import sys, gmsh
out = sys.argv[1]
gmsh.initialize()
gmsh.option.setNumber("General.Terminal", 0)
gmsh.option.setNumber("General.AbortOnError", 0)
def box(n=3):
    gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
    gmsh.model.occ.synchronize()
    for d, t in gmsh.model.getEntities(1): gmsh.model.mesh.setTransfiniteCurve(t, n + 1)
    for d, t in gmsh.model.getEntities(2):
        gmsh.model.mesh.setTransfiniteSurface(t); gmsh.model.mesh.setRecombine(2, t)
    gmsh.model.mesh.setTransfiniteVolume(1)
def groups():
    gmsh.model.addPhysicalGroup(3, [1], 7); gmsh.model.setPhysicalName(3, 7, "solid")
    gmsh.model.addPhysicalGroup(2, [1, 2], 8); gmsh.model.setPhysicalName(2, 8, "two sides")
def make(kind):
    gmsh.model.add(kind)
    save_all = 0
    if kind == "box":
        box(); groups(); gmsh.model.mesh.generate(3)
    elif kind == "periodic":
        box(); groups()
        gmsh.model.mesh.setPeriodic(2, [2], [1], [1,0,0,1, 0,1,0,0, 0,0,1,0, 0,0,0,1])
        gmsh.model.mesh.generate(3)
    elif kind == "partitioned":
        box(); groups(); gmsh.model.mesh.generate(3)
        gmsh.option.setNumber("Mesh.PartitionCreateGhostCells", 1)
        gmsh.model.mesh.partition(2); save_all = 1
    elif kind == "order2":
        box(); groups(); gmsh.model.mesh.generate(3); gmsh.model.mesh.setOrder(2)
    elif kind == "hexdom":
        gmsh.model.occ.addRectangle(0, 0, 0, 1, 1, 1); gmsh.model.occ.addRectangle(1, 0, 0, 1, 1, 2)
        gmsh.model.occ.fragment([(2, 1)], [(2, 2)]); gmsh.model.occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.34)
        gmsh.model.mesh.setRecombine(2, 1)
        gmsh.model.occ.extrude(gmsh.model.getEntities(2), 0, 0, 1, [3], recombine=True)
        gmsh.model.occ.synchronize()
        gmsh.model.mesh.generate(3); save_all = 1
    elif kind == "sparse":
        v = gmsh.model.addDiscreteEntity(3)
        pts = [(i, j, k) for k in range(3) for j in range(3) for i in range(3)]
        tags = [100000 * (len(pts) - i) + 3 for i in range(len(pts))]
        gmsh.model.mesh.addNodes(3, v, tags, [float(c) for p in pts for c in p])
        idx = lambda i, j, k: tags[i + 3 * (j + 3 * k)]
        el = []
        for k in range(2):
            for j in range(2):
                for i in range(2):
                    el += [idx(i,j,k), idx(i+1,j,k), idx(i+1,j+1,k), idx(i,j+1,k),
                           idx(i,j,k+1), idx(i+1,j,k+1), idx(i+1,j+1,k+1), idx(i,j+1,k+1)]
        gmsh.model.mesh.addElementsByType(v, 5, [90 - 7 * e for e in range(8)], el)
        save_all = 1
    elif kind == "view":
        box(); gmsh.model.mesh.generate(3); save_all = 1
    gmsh.option.setNumber("Mesh.SaveAll", save_all)
    for ver in (4.1, 4.0, 2.2):
        for b in ((0,) if ver == 4.0 else (0, 1)):
            gmsh.option.setNumber("Mesh.MshFileVersion", ver)
            gmsh.option.setNumber("Mesh.Binary", b)
            name = "%s/%s_%d_%s.msh" % (out, kind, int(round(ver * 10)), "bin" if b else "asc")
            gmsh.write(name)
            if kind == "view":
                # views follow Mesh.Binary; one of each data kind
                gmsh.option.setNumber("PostProcessing.SaveMesh", 0)
                t = gmsh.view.add("x coordinate")
                ntags, coord, _ = gmsh.model.mesh.getNodes()
                gmsh.view.addModelData(t, 0, kind, "NodeData", list(ntags), [[c] for c in coord[0::3]])
                _, et, _ = gmsh.model.mesh.getElements(3)
                t2 = gmsh.view.add("hex tag")
                gmsh.view.addModelData(t2, 0, kind, "ElementData", list(et[0]), [[float(e)] for e in et[0]])
                t3 = gmsh.view.add("corner")
                gmsh.view.addModelData(t3, 0, kind, "ElementNodeData", list(et[0]),
                                       [[e + 0.125 * k for k in range(8)] for e in et[0]])
                for v in (t, t2, t3):
                    gmsh.view.write(v, name, True)
                    gmsh.view.remove(v)
    gmsh.model.remove()
for kind in sys.argv[2:]:
    make(kind)
gmsh.finalize()
