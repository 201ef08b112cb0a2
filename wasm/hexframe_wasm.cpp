// The embind API of hexframe.wasm: api.h for JavaScript (the web page's
// worker and Node tests), with meshes held in the module behind integer handles.
//
//   load(bytes, name)        bytes: Uint8Array, ArrayBuffer or string; name
//                            picks the format (.msh, .mesh, .vtk, .vtu, .inp) and appears
//                            in messages -> {handle, nverts, nhexes, nboundary,
//                            format} or {error}
// embind checks the argument count: pass every argument (undefined or null
// where a default is wanted).
//
//   quality(handle, nworst)  nworst: number of worst hexes listed (undefined: 20)
//                            -> {nhexes, nverts, min_sj, mean_sj, inverted,
//                            below_0_2, below_0_5, histogram: number[20] (bin i
//                            is [-1 + 0.1 i, -1 + 0.1 (i + 1)), the last bin
//                            holds 1), worst: Int32Array (hex indices, worst
//                            first), sj: Float64Array (per hex)} or {error}
//   geometry(handle)         -> {positions: Float64Array [x0 y0 z0 x1 ...],
//                            hexes: Int32Array (8 per hex, 0-based, the order of
//                            mesh/numbering.h), boundary: Int32Array (4 per
//                            boundary quad, outward), boundary_hex: Int32Array
//                            (owning hex per quad)} or {error}
//   positions(handle)        -> Float64Array of the current points, or {error}
//   optimize(handle, options, progress) options: undefined or a plain object whose keys
//                            are the option registry's keywords (options()
//                            lists them: alpha, max_iter, time_limit,
//                            boundary: "features"|"corners"|"fixed", ...;
//                            hexframe/optimize/option_registry.h). Values are
//                            numbers, strings or booleans; an unknown key or a
//                            bad value is an error with the registry's message
//                            (the same as every front end's). threads is
//                            checked, then ignored (always 1 here). progress: a JS
//                            function or undefined, called with {stage,
//                            iteration, max_iter, min_sj, inverted}; returning
//                            exactly false cancels. Moves the mesh's points
//                            -> the Report as an object (report_json's fields)
//                            or {error}. The JS function must not throw.
//   reset(handle)            puts the points back to the input's -> {ok} or {error}
//   perturb(handle, amount, seed)  api.h's perturb -> {ok} or {error}
//   save(handle, options)    options undefined or {msh_version: 0|22|40|41, binary: -1|0|1}
//                            -> {bytes: Uint8Array} in the input's format
//                            (lossless: untouched bytes copied) or {error}
//   release(handle)          frees the mesh -> {ok} or {error}
//   options()                the option registry (options_json's array): per
//                            option name, keyword, group, type, default,
//                            min/max or choices, help; the web form is built
//                            from it
//   version()                "0.1.0"
//
// Errors: every function catches hexframe::Error, std::bad_alloc and
// std::exception and returns {error: "one line"}; nothing throws into JS and
// nothing aborts on bad input. Cost: that of the api.h call plus one copy of
// each array crossing the boundary (typed arrays are fresh JS objects, so a
// worker can transfer them).
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <map>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "hexframe/analysis/topology.h"
#include "hexframe/api.h"
#include "hexframe/io/by_extension.h"
#include "hexframe/optimize/option_registry.h"

using emscripten::val;

namespace hexframe {
namespace {

struct LoadedMesh {
  HexMesh mesh;
  std::vector<Eigen::Vector3d> input_points;
  HexTopology topo;
  std::string name;
};

std::map<int, std::unique_ptr<LoadedMesh>>& meshes() {
  static std::map<int, std::unique_ptr<LoadedMesh>> m;
  return m;
}

val error_object(const std::string& message) {
  val out = val::object();
  out.set("error", message);
  return out;
}

val ok_object() {
  val out = val::object();
  out.set("ok", true);
  return out;
}

// Runs f, turning every C++ exception into {error}.
template <class F>
val guarded(F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    return error_object(e.what());
  } catch (const std::bad_alloc&) {
    return error_object("out of memory (the mesh is too large for this browser tab)");
  } catch (const std::exception& e) {
    return error_object(std::string("internal error: ") + e.what());
  } catch (...) {
    return error_object("internal error: unknown exception");
  }
}

LoadedMesh& mesh_of(int handle) {
  auto it = meshes().find(handle);
  if (it == meshes().end()) throw Error("no mesh with handle " + std::to_string(handle));
  return *it->second;
}

std::string bytes_of(const val& v) {
  if (v.isString()) return v.as<std::string>();
  val u8 = val::global("Uint8Array");
  val array = val::undefined();
  if (v.instanceof(u8)) {
    array = v;
  } else if (v.instanceof(val::global("ArrayBuffer"))) {
    array = u8.new_(v);
  } else {
    throw Error("load: the bytes must be a Uint8Array, an ArrayBuffer or a string");
  }
  const std::size_t n = array["length"].as<std::size_t>();
  std::string bytes(n, '\0');
  if (n > 0) {
    val view(emscripten::typed_memory_view(n, reinterpret_cast<unsigned char*>(&bytes[0])));
    view.call<void>("set", array);
  }
  return bytes;
}

// A fresh JS typed array (constructor `type`) holding a copy of data[0, n).
template <class T>
val typed_copy(const T* data, std::size_t n, const char* type) {
  val out = val::global(type).new_(n);
  if (n > 0) out.call<void>("set", val(emscripten::typed_memory_view(n, data)));
  return out;
}

val points_array(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> flat(3 * points.size());
  for (std::size_t v = 0; v < points.size(); ++v)
    for (int k = 0; k < 3; ++k) flat[3 * v + k] = points[v][k];
  return typed_copy(flat.data(), flat.size(), "Float64Array");
}

double number_field(const val& value, const std::string& key) {
  if (!value.isNumber()) throw Error("optimize: option '" + key + "' must be a number");
  return value.as<double>();
}

int int_field(const val& value, const std::string& key) {
  const double x = number_field(value, key);
  if (x != static_cast<double>(static_cast<int>(x)))
    throw Error("optimize: option '" + key + "' must be an integer");
  return static_cast<int>(x);
}

// The text set_option reads for a JS value: a number in its shortest
// round-trip form (so the core sees exactly the double JS holds), a string as
// it is, a boolean as true/false, anything else as String(value), which the
// registry then refuses with its usual message.
std::string option_text(const val& value) {
  if (value.isNumber()) return format_number(value.as<double>());
  if (value.isString()) return value.as<std::string>();
  if (value.isTrue()) return "true";
  if (value.isFalse()) return "false";
  return val::global("String")(value).as<std::string>();
}

// Options from a plain JS object through the registry; absent keys (and
// undefined or null values) keep the core's defaults.
Options options_of(const val& js) {
  Options o;
  if (!js.isUndefined() && !js.isNull()) {
    const val keys = val::global("Object").call<val>("keys", js);
    const int nkeys = keys["length"].as<int>();
    for (int i = 0; i < nkeys; ++i) {
      const std::string key = keys[i].as<std::string>();
      const val value = js[key];
      if (value.isUndefined() || value.isNull()) continue;
      set_option(o, key, option_text(value), OptionSpelling::Keyword);
    }
  }
  o.threads = 1;  // no pthreads in this build; results do not depend on it
  return o;
}

val options_list() { return val::global("JSON").call<val>("parse", options_json()); }

val summary_object(const QualitySummary& q) {
  val out = val::object();
  out.set("min_sj", q.min_sj);
  out.set("mean_sj", q.mean_sj);
  out.set("inverted", q.inverted);
  out.set("below_0_2", q.below_0_2);
  out.set("below_0_5", q.below_0_5);
  out.set("min_edge_ratio", q.min_edge_ratio);
  out.set("collapsed", q.collapsed);
  out.set("max_condition", q.max_condition);  // Infinity when a frame is inverted
  val hist = val::array();
  for (int i = 0; i < 20; ++i) hist.set(i, q.histogram[i]);
  out.set("histogram", hist);
  return out;
}

val report_object(const Report& r) {
  val out = val::object();
  out.set("nhexes", r.nhexes);
  out.set("nverts", r.nverts);
  out.set("input", summary_object(r.input));
  out.set("output", summary_object(r.output));
  val stages = val::array();
  for (std::size_t i = 0; i < r.stages.size(); ++i) {
    const StageReport& s = r.stages[i];
    val st = val::object();
    st.set("name", s.name);
    st.set("iterations", s.iterations);
    st.set("seconds", s.seconds);
    st.set("quality", summary_object(s.quality));
    st.set("boundary_deviation", s.boundary_deviation);
    st.set("note", s.note);
    stages.set(static_cast<int>(i), st);
  }
  out.set("stages", stages);
  out.set("boundary_deviation", r.boundary_deviation);
  out.set("seconds", r.seconds);
  out.set("kept_input", r.kept_input);
  out.set("cancelled", r.cancelled);
  out.set("message", r.message);
  return out;
}

val load(val bytes, std::string name) {
  return guarded([&] {
    auto loaded = std::make_unique<LoadedMesh>();
    loaded->mesh = read_mesh_bytes(bytes_of(bytes), name);
    loaded->input_points = loaded->mesh.points;
    loaded->topo = build_topology(loaded->mesh, name);
    loaded->name = name;
    static int next_handle = 1;
    const int handle = next_handle++;
    val out = val::object();
    out.set("handle", handle);
    out.set("nverts", loaded->mesh.nverts());
    out.set("nhexes", loaded->mesh.nhexes());
    out.set("nboundary", loaded->topo.nboundary());
    out.set("format", std::string(format_name(format_of_name(name))));
    meshes()[handle] = std::move(loaded);
    return out;
  });
}

val quality(int handle, val nworst_js) {
  return guarded([&] {
    const LoadedMesh& m = mesh_of(handle);
    const int nworst = nworst_js.isNumber() ? nworst_js.as<int>() : 20;
    const QualityStats s = quality_stats(m.mesh, nworst);
    val out = summary_object(summarize(s));
    out.set("nhexes", s.nhexes);
    out.set("nverts", s.nverts);
    out.set("worst", typed_copy(s.worst.data(), s.worst.size(), "Int32Array"));
    out.set("sj", typed_copy(s.sj.data(), s.sj.size(), "Float64Array"));
    return out;
  });
}

val geometry(int handle) {
  return guarded([&] {
    const LoadedMesh& m = mesh_of(handle);
    std::vector<int> hexes(8 * m.mesh.hexes.size());
    for (std::size_t h = 0; h < m.mesh.hexes.size(); ++h)
      for (int lv = 0; lv < 8; ++lv) hexes[8 * h + lv] = m.mesh.hexes[h][lv];
    std::vector<int> quads(4 * m.topo.boundary.size()), owner(m.topo.boundary.size());
    for (std::size_t q = 0; q < m.topo.boundary.size(); ++q) {
      for (int k = 0; k < 4; ++k) quads[4 * q + k] = m.topo.boundary[q].verts[k];
      owner[q] = m.topo.boundary[q].hex;
    }
    val out = val::object();
    out.set("positions", points_array(m.mesh.points));
    out.set("hexes", typed_copy(hexes.data(), hexes.size(), "Int32Array"));
    out.set("boundary", typed_copy(quads.data(), quads.size(), "Int32Array"));
    out.set("boundary_hex", typed_copy(owner.data(), owner.size(), "Int32Array"));
    return out;
  });
}

val positions(int handle) {
  return guarded([&] { return points_array(mesh_of(handle).mesh.points); });
}

val optimize_mesh(int handle, val options_js, val progress_js) {
  return guarded([&] {
    LoadedMesh& m = mesh_of(handle);
    const Options options = options_of(options_js);
    ProgressFn progress;
    if (progress_js.typeOf().as<std::string>() == "function") {
      progress = [&progress_js](const Progress& p) {
        val info = val::object();
        info.set("stage", p.stage);
        info.set("iteration", p.iteration);
        info.set("max_iter", p.max_iter);
        info.set("min_sj", p.min_sj);
        info.set("inverted", p.inverted);
        return !progress_js(info).isFalse();
      };
    }
    return report_object(optimize(m.mesh, options, progress));
  });
}

val reset(int handle) {
  return guarded([&] {
    LoadedMesh& m = mesh_of(handle);
    m.mesh.points = m.input_points;
    return ok_object();
  });
}

val perturb_mesh(int handle, double amount, unsigned seed) {
  return guarded([&] {
    perturb(mesh_of(handle).mesh, amount, seed);
    return ok_object();
  });
}

val save(int handle, val options_js) {
  return guarded([&] {
    const LoadedMesh& m = mesh_of(handle);
    WriteOptions w;
    if (!options_js.isUndefined() && !options_js.isNull()) {
      const val version = options_js["msh_version"];
      const val binary = options_js["binary"];
      if (!version.isUndefined()) w.msh_version = int_field(version, "msh_version");
      if (!binary.isUndefined()) w.binary = int_field(binary, "binary");
    }
    const std::string bytes = write_mesh_bytes(m.mesh, m.name, w);
    val out = val::object();
    out.set("bytes", typed_copy(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                                "Uint8Array"));
    return out;
  });
}

val release(int handle) {
  return guarded([&] {
    if (meshes().erase(handle) == 0) throw Error("no mesh with handle " + std::to_string(handle));
    return ok_object();
  });
}

std::string version_string() { return version(); }

}  // namespace
}  // namespace hexframe

EMSCRIPTEN_BINDINGS(hexframe) {
  using namespace emscripten;
  function("load", &hexframe::load);
  function("quality", &hexframe::quality);
  function("geometry", &hexframe::geometry);
  function("positions", &hexframe::positions);
  function("optimize", &hexframe::optimize_mesh);
  function("reset", &hexframe::reset);
  function("perturb", &hexframe::perturb_mesh);
  function("save", &hexframe::save);
  function("release", &hexframe::release);
  function("options", &hexframe::options_list);
  function("version", &hexframe::version_string);
}
