// hexframe convert IN OUT [--msh-version V] [--binary | --ascii] [--in-place]
#include <filesystem>

#include "args.h"
#include "commands.h"
#include "hexframe/api.h"

namespace hexframe::cli {

const char* const kConvertHelp =
    "usage: hexframe convert IN OUT [--msh-version 22|40|41] [--binary | --ascii]\n"
    "\n"
    "Reads IN and writes OUT in the format of OUT's extension (.msh, .mesh, .vtk,\n"
    ".vtu, .inp).\n"
    "MSH to MSH keeps every section (entities, physical groups, periodic links,\n"
    "data, unknown sections); with no version or mode given, the input's are kept\n"
    "and the output is byte-identical. OUT is written atomically.\n"
    "\n"
    "  --msh-version V  22, 40 or 41 (default: the input's; 41 for non-MSH inputs)\n"
    "  --binary         binary MSH, VTK or VTU   --ascii  text (default: the input's)\n"
    "  --in-place       allow OUT to be IN\n";

void check_not_input(const std::string& input, const std::string& output, bool in_place) {
  std::error_code ec;
  if (!in_place && std::filesystem::exists(output, ec) &&
      std::filesystem::equivalent(input, output, ec))
    throw UsageError("output '" + output + "' is the input file; pass --in-place to overwrite it");
}

WriteOptions write_options(const Args& args) {
  WriteOptions w;
  w.msh_version = args.get_int("msh-version", 0);
  if (w.msh_version != 0 && w.msh_version != 22 && w.msh_version != 40 && w.msh_version != 41)
    throw UsageError("--msh-version must be 22, 40 or 41");
  if (args.has("binary") && args.has("ascii")) throw UsageError("--binary and --ascii exclude each other");
  if (args.has("binary")) w.binary = 1;
  if (args.has("ascii")) w.binary = 0;
  return w;
}

int cmd_convert(const std::vector<std::string>& argv) {
  Args args(argv, {"binary", "ascii", "in-place"}, {"msh-version"});
  if (args.positional().size() != 2) throw UsageError("expects IN and OUT");
  const std::string& in = args.positional()[0];
  const std::string& out = args.positional()[1];
  const WriteOptions w = write_options(args);
  check_not_input(in, out, args.has("in-place"));
  const HexMesh mesh = read_mesh(in);
  write_mesh(mesh, out, w);
  return 0;
}

}  // namespace hexframe::cli
