// hexframe._core: the pybind11 binding under python/hexframe/__init__.py.
//
// Arrays arrive checked by __init__.py: points C-contiguous float64 (n, 3),
// hexes C-contiguous int64 (m, 8) with indices in [0, n), locked uint8 (n,)
// or (0,). The checks here are the core's own (validate_mesh, the manifold
// check of build_topology, the option registry); hexframe::Error becomes
// hexframe.Error, a subclass of ValueError. An option name the registry does
// not know raises TypeError naming it. optimize releases the GIL while it
// runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hexframe/api.h"
#include "hexframe/optimize/option_registry.h"

namespace py = pybind11;

namespace {

using Points = py::array_t<double, py::array::c_style>;
using Hexes = py::array_t<std::int64_t, py::array::c_style>;
using Locked = py::array_t<std::uint8_t, py::array::c_style>;

hexframe::HexMesh mesh_from_arrays(const Points& points, const Hexes& hexes, const Locked* locked) {
  hexframe::HexMesh mesh;
  const auto p = points.unchecked<2>();
  mesh.points.resize(p.shape(0));
  for (py::ssize_t v = 0; v < p.shape(0); ++v) mesh.points[v] = {p(v, 0), p(v, 1), p(v, 2)};
  const auto h = hexes.unchecked<2>();
  mesh.hexes.resize(h.shape(0));
  for (py::ssize_t e = 0; e < h.shape(0); ++e)
    for (int lv = 0; lv < 8; ++lv) mesh.hexes[e][lv] = static_cast<int>(h(e, lv));
  mesh.hex_tags.assign(mesh.hexes.size(), 0);
  if (locked && locked->size() > 0) {
    const auto l = locked->unchecked<1>();
    mesh.locked.assign(l.data(0), l.data(0) + l.shape(0));
  }
  return mesh;
}

Points points_array(const hexframe::HexMesh& mesh) {
  Points out({static_cast<py::ssize_t>(mesh.points.size()), py::ssize_t(3)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t v = 0; v < mesh.points.size(); ++v)
    for (int c = 0; c < 3; ++c) o(v, c) = mesh.points[v][c];
  return out;
}

Hexes hexes_array(const hexframe::HexMesh& mesh) {
  Hexes out({static_cast<py::ssize_t>(mesh.hexes.size()), py::ssize_t(8)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t e = 0; e < mesh.hexes.size(); ++e)
    for (int lv = 0; lv < 8; ++lv) o(e, lv) = mesh.hexes[e][lv];
  return out;
}

// Options from (keyword, value text) pairs, in order, through the registry.
hexframe::Options options_from(const std::vector<std::pair<std::string, std::string>>& pairs) {
  hexframe::Options options;
  for (const auto& [name, text] : pairs) {
    if (!hexframe::find_option(name))
      throw py::type_error(hexframe::unknown_option_message(name, hexframe::OptionSpelling::Keyword));
    hexframe::set_option(options, name, text, hexframe::OptionSpelling::Keyword);
  }
  return options;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "hexframe's C++ core; use the hexframe package, not this module";
  py::register_exception<hexframe::Error>(m, "Error", PyExc_ValueError);

  m.def("version", [] { return std::string(hexframe::version()); });
  m.def("options_json", [] { return hexframe::options_json(); });
  m.def("is_option", [](const std::string& name) { return hexframe::find_option(name) != nullptr; });

  // (new points, report JSON).
  m.def("optimize", [](const Points& points, const Hexes& hexes, const Locked& locked,
                       const std::vector<std::pair<std::string, std::string>>& pairs) {
    const hexframe::Options options = options_from(pairs);
    hexframe::HexMesh mesh = mesh_from_arrays(points, hexes, &locked);
    std::string json;
    {
      py::gil_scoped_release release;
      hexframe::validate_mesh(mesh, "hexframe.optimize");
      const hexframe::HexTopology topology = hexframe::build_topology(mesh, "hexframe.optimize");
      json = hexframe::report_json(hexframe::optimize_with_topology(mesh, topology, options));
    }
    return py::make_tuple(points_array(mesh), json);
  });

  m.def("check_options", [](const std::vector<std::pair<std::string, std::string>>& pairs) {
    options_from(pairs);
  });

  m.def("quality", [](const Points& points, const Hexes& hexes) {
    const hexframe::HexMesh mesh = mesh_from_arrays(points, hexes, nullptr);
    hexframe::validate_mesh(mesh, "hexframe.quality");
    return hexframe::quality_json(hexframe::quality_stats(mesh));
  });

  m.def("read", [](const std::string& path) {
    const hexframe::HexMesh mesh = hexframe::read_mesh(path);
    return py::make_tuple(points_array(mesh), hexes_array(mesh));
  });

  m.def("write", [](const std::string& path, const Points& points, const Hexes& hexes) {
    const hexframe::HexMesh mesh = mesh_from_arrays(points, hexes, nullptr);
    hexframe::validate_mesh(mesh, path);
    hexframe::write_mesh(mesh, path);
  });
}
