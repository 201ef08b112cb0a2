// hexframe convert IN OUT [--msh-version V] [--binary | --ascii] [--drop-unsupported]
// [--reorient] [--in-place]
#include <filesystem>

#include "args.h"
#include "commands.h"
#include "hexframe/analysis/mirrored_hexes.h"
#include "hexframe/api.h"
#include "hexframe/io/reorient_hexes.h"
#include "outputs.h"
#include "signals.h"

namespace hexframe::cli {

const char* const kConvertHelp =
    "usage: hexframe convert IN OUT [--msh-version 22|40|41] [--binary | --ascii]\n"
    "       [--drop-unsupported] [--reorient] [--in-place]\n"
    "\n"
    "Reads IN and writes OUT in the format of OUT's extension (.msh, .mesh, .vtk,\n"
    ".vtu, .inp; .exo and .e in a build with Exodus II).\n"
    "MSH to MSH keeps every section (entities, physical groups, periodic links,\n"
    "data, unknown sections); with no version or mode given, the input's are kept\n"
    "and the output is byte-identical. Another format carries the hexahedra and\n"
    "boundary quadrangles (Exodus: the hexahedra only); an input with\n"
    "other elements (tetrahedra, prisms, lines, ...) is refused, naming each kind\n"
    "and its count, unless --drop-unsupported. OUT is written atomically.\n"
    "\n"
    "  --msh-version V     22, 40 or 41 (default: the input's; 41 for non-MSH inputs)\n"
    "  --binary            binary MSH, VTK or VTU   --ascii  text (default: the input's)\n"
    "  --drop-unsupported  write OUT without the elements its format cannot hold\n"
    "  --reorient          renumber every hex of a mirrored mesh (each hex's vertices\n"
    "                      listed in the mirror order, so every hex is inverted) to\n"
    "                      the standard order; no vertex moves. Refused on a mesh\n"
    "                      that is not mirrored\n"
    "  --in-place          allow OUT to be IN\n";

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
  Args args(argv, {"binary", "ascii", "in-place", "drop-unsupported", "reorient"}, {"msh-version"});
  if (args.positional().size() != 2) throw UsageError("expects IN and OUT");
  const std::string& in = args.positional()[0];
  const std::string& out = args.positional()[1];
  WriteOptions w = write_options(args);
  w.drop_unsupported = args.has("drop-unsupported");
  check_outputs(in, out, "", args.has("in-place"));
  set_phase("reading " + in);
  HexMesh mesh = read_mesh(in);
  if (args.has("reorient")) {
    const int mirrored = mirrored_hexes(mesh);
    if (mirrored < kMirroredFraction * mesh.nhexes())
      throw Error(in + ": not mirrored (" + std::to_string(mirrored) + " of " + std::to_string(mesh.nhexes()) +
                  " hexes are inverted and valid in the mirror order); --reorient would invert the rest");
    reorient_hexes(mesh);
  }
  check_elements_carried(mesh, out, args.has("drop-unsupported"));
  write_outputs(mesh, out, w);
  return 0;
}

}  // namespace hexframe::cli
