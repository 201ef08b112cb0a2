/* hexframe_gmsh C ABI: optimize the hexahedra of the current Gmsh model in
 * place from any language that can load a shared library (Python's ctypes in
 * hexframe_gmsh.py). The library links the same libgmsh.so as Gmsh's own
 * Python module, so it sees the model of the calling process.
 *
 * hexframe_gmsh_optimize(options_json, &report_json):
 *   options_json  a flat JSON object of hexframe's options, keyed by their
 *                 names in keyword spelling (hexframe/optimize/
 *                 option_registry.h; hexframe_gmsh_options lists them), e.g.
 *                 {"alpha": 100, "max_iter": 10, "time_limit": 60};
 *                 NULL or "" means the defaults.
 *   report_json   receives a malloc'ed JSON text to free with
 *                 hexframe_gmsh_free: on success the core's report (hexes,
 *                 input/output quality, stages, kept_input, ...) plus a "gmsh"
 *                 object describing the translation; on failure
 *                 {"error": "one line message"}, with "unknown_option":
 *                 true|false on bad options (an unknown name, or a bad value).
 *   returns       0 on success, 1 on a hexframe or Gmsh error (the model is
 *                 unchanged then), 2 on bad options.
 * Never throws; never leaves Gmsh busy. Not reentrant (one Gmsh). */
#ifndef HEXFRAME_GMSH_C_H
#define HEXFRAME_GMSH_C_H

#ifdef __cplusplus
extern "C" {
#endif

#define HEXFRAME_GMSH_C_API __attribute__((visibility("default")))

HEXFRAME_GMSH_C_API int hexframe_gmsh_optimize(const char* options_json, char** report_json);
/* The same, with a progress callback: called after each optimizer iteration
 * with the stage name ("frame", "untangle", "polish"), the 1-based
 * iteration, the stage's iteration limit, the current min SJ and inverted
 * count, and `user`; returning 0 cancels (the report then says
 * "cancelled": true; the result so far is written if it is not worse than
 * the input). NULL = none. */
typedef int (*hexframe_gmsh_progress_fn)(const char* stage, int iteration, int max_iter,
                                         double min_sj, int inverted, void* user);
HEXFRAME_GMSH_C_API int hexframe_gmsh_optimize_progress(const char* options_json, char** report_json,
                                                        hexframe_gmsh_progress_fn progress,
                                                        void* user);
HEXFRAME_GMSH_C_API void hexframe_gmsh_free(char* text);
HEXFRAME_GMSH_C_API const char* hexframe_gmsh_version(void);
/* The option registry as a static JSON array (hexframe::options_json): per
 * option its name, keyword, type, default, range or choices, and help. */
HEXFRAME_GMSH_C_API const char* hexframe_gmsh_options(void);

#ifdef __cplusplus
}
#endif

#endif
