"""hexframe.gmsh: the Gmsh plugin's module under the package, the same
module object as hexframe_gmsh whichever is imported first. Skipped when
the Gmsh plugin (hexframe_gmsh.py) or the gmsh Python module is absent."""
import os
import subprocess
import sys

import pytest

import hexframe

pytest.importorskip("gmsh")
if not os.path.isfile(os.path.join(os.path.dirname(os.path.dirname(hexframe.__file__)),
                                   "hexframe_gmsh.py")):
    pytest.skip("the Gmsh plugin is not built", allow_module_level=True)


@pytest.mark.parametrize("first,second", [("hexframe.gmsh", "hexframe_gmsh"),
                                          ("hexframe_gmsh", "hexframe.gmsh")])
def test_one_module_whichever_comes_first(first, second):
    code = ("import importlib, sys; a = importlib.import_module(%r); b = importlib.import_module(%r);"
            "import hexframe.gmsh, hexframe_gmsh;"
            "assert hexframe.gmsh.optimize is hexframe_gmsh.optimize;"
            "assert hexframe.gmsh.HexframeError is hexframe_gmsh.HexframeError" % (first, second))
    subprocess.run([sys.executable, "-c", code], check=True, env=os.environ.copy())


def test_optimize_the_current_model():
    import gmsh
    import hexframe.gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("box")
        gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
        gmsh.model.occ.synchronize()
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.5)
        gmsh.model.mesh.generate(3)
        hex_tags, _ = gmsh.model.mesh.getElementsByType(5)
        report = hexframe.gmsh.optimize(max_iter=3)
        assert report["hexes"] == len(hex_tags) > 0
        assert report["output"]["inverted"] == 0
        with pytest.raises(TypeError, match="max_itr"):
            hexframe.gmsh.optimize(max_itr=3)
    finally:
        gmsh.finalize()
