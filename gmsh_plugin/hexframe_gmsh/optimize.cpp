#include "hexframe_gmsh/optimize.h"

#include <gmsh.h>

#include <chrono>
#include <sstream>

#include "hexframe/optimize/quality_order.h"
#include "hexframe_gmsh/cad_surface.h"
#include "hexframe_gmsh/gmsh_call.h"
#include "hexframe_gmsh/model_mesh.h"
#include "hexframe_gmsh/write_back.h"

namespace hexframe::gmsh {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Options::boundary.mode applied to Gmsh's classes.
BoundaryClasses apply_mode(BoundaryClasses classes, BoundaryMode mode) {
  if (mode == BoundaryMode::Features) return classes;
  for (std::size_t v = 0; v < classes.vert_class.size(); ++v) {
    VertClass& c = classes.vert_class[v];
    if (c == VertClass::Surface || c == VertClass::Feature || c == VertClass::Corner) {
      c = mode == BoundaryMode::Fixed ? VertClass::Fixed : VertClass::Corner;
      classes.vert_entity[v] = -1;
    }
  }
  return classes;
}

// Gmsh logs a warning per failed projection; quiet while we query, restored after.
class QuietGmsh {
 public:
  QuietGmsh() {
    try {
      ::gmsh::option::getNumber("General.Verbosity", verbosity_);
      ::gmsh::option::setNumber("General.Verbosity", 0);
    } catch (...) {
      verbosity_ = -1;
    }
  }
  ~QuietGmsh() {
    try {
      if (verbosity_ >= 0) ::gmsh::option::setNumber("General.Verbosity", verbosity_);
    } catch (...) {
    }
  }

 private:
  double verbosity_ = -1;
};

}  // namespace

Report optimize(const Options& options, const ProgressFn& progress, RunInfo* info_out,
                const CoreOptimizer& core_in) {
  const CoreOptimizer core = core_in ? core_in : CoreOptimizer(&hexframe::optimize);
  RunInfo info;
  require_gmsh_initialized();
  const QuietGmsh quiet;
  auto t0 = std::chrono::steady_clock::now();
  ModelMesh mm = read_model_mesh();
  const CadSurface cad(mm, options.threads);
  info.seconds_read = seconds_since(t0);

  info.nhexes = mm.mesh.nhexes();
  info.nverts = mm.mesh.nverts();
  info.locked = mm.nlocked;
  info.periodic_slaves = static_cast<int>(mm.periodic.size());
  info.npatches = mm.classes.npatches;
  info.ncurves = mm.classes.ncurves;
  info.mesh_only_patches = cad.n_mesh_only_patches();
  info.mesh_only_curves = cad.n_mesh_only_curves();
  info.discrete = !cad.any_cad();
  info.partitioned = mm.partitioned;
  for (VertClass c : mm.classes.vert_class) {
    switch (c) {
      case VertClass::Corner: ++info.corners; break;
      case VertClass::Feature: ++info.features; break;
      case VertClass::Surface: ++info.surfaces; break;
      case VertClass::Interior: ++info.interior; break;
      case VertClass::Fixed: ++info.fixed; break;
    }
  }

  const std::vector<Eigen::Vector3d> input = mm.mesh.points;
  const QualityStats input_stats = quality_stats(mm.mesh, input, 10, options.threads);
  const BoundaryClasses classes = apply_mode(mm.classes, options.boundary.mode);

  t0 = std::chrono::steady_clock::now();
  Report report = core(mm.mesh, options, progress, &classes, &cad);
  if (!mm.periodic.empty() && !report.cancelled &&
      follow_periodic_masters(mm, mm.mesh.points) > 0) {
    // Slaves jumped to their masters' images: let their neighbours adapt
    // with every periodic node held.
    BoundaryClasses held = classes;
    for (const PeriodicLink& link : mm.periodic) {
      held.vert_class[link.slave] = VertClass::Fixed;
      held.vert_class[link.master] = VertClass::Fixed;
      held.vert_entity[link.slave] = held.vert_entity[link.master] = -1;
    }
    Report second = core(mm.mesh, options, progress, &held, &cad);
    for (StageReport s : second.stages) {
      s.name += " (periodic pass)";
      report.stages.push_back(s);
    }
    report.seconds += second.seconds;
    report.cancelled = report.cancelled || second.cancelled;
    info.periodic_second_pass = true;
  }
  info.seconds_core = seconds_since(t0);
  info.cad_queries = cad.cad_queries();
  info.seconds_cad = cad.cad_seconds();

  t0 = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3d> written = mm.mesh.points;
  std::vector<NodeUpdate> updates =
      snap_to_model(mm, written, cad, input, &info.nodes_unparametrized);
  const QualityStats output_stats = quality_stats(mm.mesh, written, 10, options.threads);
  report.nhexes = mm.mesh.nhexes();
  report.nverts = mm.mesh.nverts();
  report.input = summarize(input_stats);
  // The core's rule (quality_order.h) on the nodes as written onto the CAD:
  // fewer inverted wins over a higher minimum.
  if (worse_than(output_stats, input_stats)) {
    report.kept_input = true;
    report.output = report.input;
    report.message = "kept the input: the result on the CAD was worse than the input";
    updates.clear();
  } else {
    report.output = summarize(output_stats);
    apply_updates(mm, updates);
  }
  info.nodes_written = static_cast<int>(updates.size());
  info.seconds_write = seconds_since(t0);
  if (info_out) *info_out = info;
  return report;
}

std::string run_info_json(const RunInfo& i) {
  std::ostringstream o;
  auto b = [](bool x) { return x ? "true" : "false"; };
  o << "{\"hexes\":" << i.nhexes << ",\"vertices\":" << i.nverts << ",\"corners\":" << i.corners
    << ",\"features\":" << i.features << ",\"surfaces\":" << i.surfaces
    << ",\"interior\":" << i.interior << ",\"fixed\":" << i.fixed << ",\"locked\":" << i.locked
    << ",\"periodic_slaves\":" << i.periodic_slaves << ",\"patches\":" << i.npatches
    << ",\"curves\":" << i.ncurves << ",\"mesh_only_patches\":" << i.mesh_only_patches
    << ",\"mesh_only_curves\":" << i.mesh_only_curves << ",\"discrete\":" << b(i.discrete)
    << ",\"partitioned\":" << b(i.partitioned)
    << ",\"periodic_second_pass\":" << b(i.periodic_second_pass)
    << ",\"nodes_written\":" << i.nodes_written
    << ",\"nodes_unparametrized\":" << i.nodes_unparametrized << ",\"cad_queries\":" << i.cad_queries << ",\"seconds_cad\":" << i.seconds_cad
    << ",\"seconds_read\":" << i.seconds_read
    << ",\"seconds_core\":" << i.seconds_core << ",\"seconds_write\":" << i.seconds_write << "}";
  return o.str();
}

}  // namespace hexframe::gmsh
