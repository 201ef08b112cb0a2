"""hexframe_gmsh: optimize the hexahedra of the current Gmsh model in place.

Use it in a script that did ``import gmsh`` and meshed a model with hexahedra::

    import gmsh, hexframe_gmsh
    gmsh.initialize()
    ...                                  # build or open a model
    gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 2)
    gmsh.model.mesh.generate(3)
    report = hexframe_gmsh.optimize(alpha=100, beta=100, max_iter=10)
    print(report["input"]["min_sj"], "->", report["output"]["min_sj"])
    gmsh.write("part.msh")

``optimize(progress=None, **options)`` takes hexframe's options as keywords:
the names of ``hexframe optimize --help`` with ``_`` for ``-`` (alpha,
max_iter, time_limit, feature_angle, boundary="corners", ...; ``options()``
lists them with type, default, range and help). It moves the
nodes of the same in-process Gmsh model with gmsh.model.mesh.setNode (with new
parametric coordinates, every boundary node on its CAD entity) and returns the
report as a dict: hexes, vertices, input/output quality (min_sj, avg_sj,
inverted, below_0_2, below_0_5, histogram), stages, kept_input, and "gmsh"
(classification counts, discrete, nodes_written, timings). ``progress``, if
given, is called as progress(stage, iteration, max_iter, min_sj, inverted)
after each optimizer iteration; returning False cancels.

Errors raise HexframeError; an unknown keyword raises TypeError and a bad
value ValueError, with the message every hexframe front end gives (e.g.
"option --alpha: -5 is out of range [0, inf)"). The model is unchanged
then. The shared library libhexframe_gmsh_c.so is found next to this file,
in ../lib, or at $HEXFRAME_GMSH_LIB. It links the same libgmsh.so as Gmsh's
Python module, so both see one Gmsh.
"""

import ctypes
import json
import os

__all__ = ["optimize", "options", "version", "HexframeError", "library_path"]


class HexframeError(RuntimeError):
    """A hexframe or Gmsh error reported by the optimizer."""


_lib = None
_PROGRESS = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_int,
                             ctypes.c_double, ctypes.c_int, ctypes.c_void_p)


def library_path():
    """The path of libhexframe_gmsh_c.so that optimize() loads."""
    env = os.environ.get("HEXFRAME_GMSH_LIB")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (os.path.join(here, "libhexframe_gmsh_c.so"),
                      os.path.join(here, "..", "lib", "libhexframe_gmsh_c.so")):
        if os.path.exists(candidate):
            return os.path.normpath(candidate)
    raise HexframeError("libhexframe_gmsh_c.so not found next to %s or in ../lib "
                        "(set HEXFRAME_GMSH_LIB)" % here)


def _load():
    global _lib
    if _lib is None:
        import gmsh  # noqa: F401  load libgmsh first: the library must share it
        lib = ctypes.CDLL(library_path(), mode=ctypes.RTLD_GLOBAL)
        lib.hexframe_gmsh_optimize_progress.argtypes = [
            ctypes.c_char_p, ctypes.POINTER(ctypes.c_void_p), _PROGRESS, ctypes.c_void_p]
        lib.hexframe_gmsh_optimize_progress.restype = ctypes.c_int
        lib.hexframe_gmsh_free.argtypes = [ctypes.c_void_p]
        lib.hexframe_gmsh_free.restype = None
        lib.hexframe_gmsh_version.argtypes = []
        lib.hexframe_gmsh_version.restype = ctypes.c_char_p
        lib.hexframe_gmsh_options.argtypes = []
        lib.hexframe_gmsh_options.restype = ctypes.c_char_p
        _lib = lib
    return _lib


def version():
    """hexframe's version string."""
    return _load().hexframe_gmsh_version().decode()


def options():
    """The options optimize() takes, as a list of dicts (name, keyword, group,
    type, default, min, max, min_open, max_open, choices, aliases, help), in
    the order of ``hexframe optimize --help``."""
    return json.loads(_load().hexframe_gmsh_options().decode())


def _option_value(value):
    """A keyword's value for the options JSON. Numbers, strings and booleans
    pass as they are; anything else goes as its text, so that the core (which
    checks the name first) refuses it with its own message."""
    if isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def optimize(progress=None, **options):
    """Optimize the current Gmsh model's hexahedra in place; returns the report dict.

    progress: optional callable(stage, iteration, max_iter, min_sj, inverted)
    called after each optimizer iteration; returning False cancels (the result
    so far is written if it is not worse than the input, and the report has
    "cancelled": true). An exception raised by progress cancels and is
    re-raised here.
    """
    lib = _load()
    clean = {key: _option_value(value) for key, value in options.items() if value is not None}
    errors = []

    def trampoline(stage, iteration, max_iter, min_sj, inverted, _user):
        try:
            return 0 if progress(stage.decode(), iteration, max_iter, min_sj, inverted) is False else 1
        except BaseException as e:  # never let an exception cross the C boundary
            errors.append(e)
            return 0
    callback = _PROGRESS(trampoline) if progress is not None else _PROGRESS()
    out = ctypes.c_void_p()
    code = lib.hexframe_gmsh_optimize_progress(json.dumps(clean).encode(), ctypes.byref(out),
                                               callback, None)
    try:
        text = ctypes.string_at(out.value).decode() if out.value else "{}"
    finally:
        if out.value:
            lib.hexframe_gmsh_free(out)
    report = json.loads(text)
    if errors:
        raise errors[0]
    if code == 2:
        if report.get("unknown_option"):
            raise TypeError(report.get("error", "unknown option"))
        raise ValueError(report.get("error", "bad options"))
    if code != 0:
        raise HexframeError(report.get("error", "hexframe_gmsh_optimize failed (%d)" % code))
    return report
