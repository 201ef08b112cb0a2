#include "outputs.h"

#include <filesystem>

#include "commands.h"
#include "hexframe/io/atomic_file.h"
#include "hexframe/io/by_extension.h"
#include "hexframe/io/element_loss.h"
#include "signals.h"

namespace hexframe::cli {

namespace {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec1, ec2;
  if (fs::exists(a, ec1) && fs::exists(b, ec2)) return fs::equivalent(a, b, ec1);
  const fs::path ca = fs::weakly_canonical(a, ec1), cb = fs::weakly_canonical(b, ec2);
  return !ec1 && !ec2 && ca == cb;
}

}  // namespace

void check_outputs(const std::string& input, const std::string& mesh_out, const std::string& report_out,
                   bool in_place) {
  if (format_of_name(mesh_out) == Format::Unknown)
    throw Error(mesh_out + ": unknown output format (expected " + std::string(known_extensions()) + ")");
  check_not_input(input, mesh_out, in_place);
  if (!report_out.empty()) {
    if (same_file(report_out, input))
      throw Error(report_out + ": the --report file is the input file; name another");
    if (same_file(report_out, mesh_out))
      throw Error(report_out + ": the --report file is the output mesh (-o); name another");
  }
  check_can_create(mesh_out);
  if (!report_out.empty()) check_can_create(report_out);
}

void check_elements_carried(const HexMesh& mesh, const std::string& out, bool allow_loss) {
  if (!allow_loss) refuse_element_loss(mesh, format_of_name(out), out);
}

void write_outputs(const HexMesh& mesh, const std::string& out, const WriteOptions& options,
                   const std::string& report_out, const std::string& report_text) {
  set_phase("writing " + out);
  AtomicFile mesh_file(out);
  write_mesh_to(mesh, out, options, [&](const char* data, std::size_t n) { mesh_file.write(data, n); });
  mesh_file.finish();
  const std::string done = "printing the summary (" + out + " is written)";
  if (report_out.empty()) {
    begin_commit();
    mesh_file.commit();
    set_phase(done);
    return;
  }
  set_phase("writing " + report_out);
  AtomicFile report_file(report_out);
  report_file.write(report_text.data(), report_text.size());
  report_file.finish();
  begin_commit();
  report_file.commit();
  mesh_file.commit();
  set_phase(done);
}

}  // namespace hexframe::cli
