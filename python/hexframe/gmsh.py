"""hexframe.gmsh: optimize the hexahedra of the current Gmsh model in place.

The same module object as ``hexframe_gmsh`` (gmsh_plugin/python, ctypes on
libhexframe_gmsh_c.so), under the package's name; ``import hexframe_gmsh``
keeps working and shares its state (the loaded library) with this one::

    import gmsh
    import hexframe.gmsh
    ...                                  # gmsh.initialize(), a model, generate(3)
    report = hexframe.gmsh.optimize(max_iter=10)

optimize(progress=None, **options), options(), version(), library_path()
and HexframeError are hexframe_gmsh's; see its docstring. Present only when
the Gmsh plugin was built: otherwise importing this module raises
ImportError.
"""
import importlib.util as _util
import os as _os
import sys as _sys


def _load_hexframe_gmsh():
    # hexframe_gmsh.py sits beside the package directory, in build/python and
    # in site-packages alike; load it from there under its own name, so that
    # `import hexframe_gmsh` later returns this same module.
    if "hexframe_gmsh" in _sys.modules:
        return _sys.modules["hexframe_gmsh"]
    path = _os.path.join(_os.path.dirname(_os.path.dirname(_os.path.abspath(__file__))),
                         "hexframe_gmsh.py")
    if not _os.path.isfile(path):
        raise ImportError("hexframe.gmsh needs hexframe_gmsh.py beside the hexframe package "
                          "(the Gmsh plugin was not built or installed): %s" % path)
    spec = _util.spec_from_file_location("hexframe_gmsh", path)
    module = _util.module_from_spec(spec)
    _sys.modules["hexframe_gmsh"] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del _sys.modules["hexframe_gmsh"]
        raise
    return module


_impl = _load_hexframe_gmsh()
optimize = _impl.optimize
options = _impl.options
version = _impl.version
library_path = _impl.library_path
HexframeError = _impl.HexframeError
__all__ = list(_impl.__all__)
