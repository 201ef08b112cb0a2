// The extern "C" entry of hexframe_gmsh_c.h over hexframe::gmsh::optimize.
#include "hexframe_gmsh_c.h"

#include <cstdlib>
#include <cstring>
#include <string>

#include "hexframe/api.h"
#include "hexframe/optimize/option_registry.h"
#include "hexframe_gmsh/optimize.h"
#include "hexframe_gmsh/option_keys.h"

namespace {

char* dup(const std::string& s) {
  char* out = static_cast<char*>(std::malloc(s.size() + 1));
  if (out) std::memcpy(out, s.c_str(), s.size() + 1);
  return out;
}

int fail(char** report_json, int code, const std::string& message) {
  if (report_json) *report_json = dup("{\"error\":" + hexframe::json_string(message) + "}");
  return code;
}

}  // namespace

extern "C" int hexframe_gmsh_optimize_progress(const char* options_json, char** report_json,
                                               hexframe_gmsh_progress_fn progress_fn, void* user) {
  if (report_json) *report_json = nullptr;
  hexframe::Options options;
  bool unknown_name = false;
  try {
    hexframe::gmsh::set_json_options(options, options_json ? options_json : "", &unknown_name);
  } catch (const std::exception& e) {
    if (report_json)
      *report_json = dup("{\"error\":" + hexframe::json_string(e.what()) +
                         ",\"unknown_option\":" + (unknown_name ? "true" : "false") + "}");
    return 2;
  }
  try {
    hexframe::ProgressFn progress;
    if (progress_fn)
      progress = [progress_fn, user](const hexframe::Progress& p) {
        return progress_fn(p.stage.c_str(), p.iteration, p.max_iter, p.min_sj, p.inverted, user) != 0;
      };
    hexframe::gmsh::RunInfo info;
    const hexframe::Report report = hexframe::gmsh::optimize(options, progress, &info);
    std::string json = hexframe::report_json(report);
    json.pop_back();  // the closing brace
    json += ",\"gmsh\":" + hexframe::gmsh::run_info_json(info) + "}";
    if (report_json) *report_json = dup(json);
    return 0;
  } catch (const std::exception& e) {
    return fail(report_json, 1, e.what());
  } catch (...) {
    return fail(report_json, 1, "unknown error");
  }
}

extern "C" int hexframe_gmsh_optimize(const char* options_json, char** report_json) {
  return hexframe_gmsh_optimize_progress(options_json, report_json, nullptr, nullptr);
}

extern "C" void hexframe_gmsh_free(char* text) { std::free(text); }

extern "C" const char* hexframe_gmsh_version(void) { return hexframe::version(); }

extern "C" const char* hexframe_gmsh_options(void) {
  static const std::string json = hexframe::options_json();
  return json.c_str();
}
