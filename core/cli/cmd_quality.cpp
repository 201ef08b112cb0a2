// hexframe quality FILE [--json] [--worst N]
#include <cstdio>

#include "args.h"
#include "commands.h"
#include "hexframe/analysis/mirrored_hexes.h"
#include "hexframe/api.h"
#include "quality_table.h"

namespace hexframe::cli {

const char* const kQualityHelp =
    "usage: hexframe quality FILE [--json] [--worst N]\n"
    "\n"
    "Prints the scaled Jacobian (Verdict's hex measure: minimum over the 8 corner\n"
    "frames and the centre frame) of every hex, summarized: counts, min, mean,\n"
    "hexes inverted (SJ <= 0), below 0.2 and 0.5, a histogram, the worst hexes\n"
    "(1-based, in file order). A hex with a zero-length edge counts as -1.\n"
    "Since the SJ cannot see an edge shrinking towards zero, it also prints the\n"
    "lowest edge ratio (shortest / longest edge of a hex; the reciprocal of\n"
    "Verdict's), the hexes collapsed below 1e-3, and Verdict's largest hex\n"
    "condition number (inf when a frame is inverted).\n"
    "\n"
    "  --json     one JSON object on stdout: hexes, vertices, min_sj, avg_sj,\n"
    "             inverted, below_0_2, below_0_5, min_edge_ratio, collapsed,\n"
    "             max_condition (1e30 when infinite), histogram (20 bins of 0.1\n"
    "             from -1), worst\n"
    "  --worst N  how many worst hexes to list (default 10)\n";

int cmd_quality(const std::vector<std::string>& argv) {
  Args args(argv, {"json"}, {"worst"});
  if (args.positional().size() != 1) throw UsageError("expects exactly one FILE");
  const std::string& path = args.positional()[0];
  const int nworst = args.get_int("worst", 10);
  if (nworst < 0) throw UsageError("--worst must be >= 0");
  const HexMesh mesh = read_mesh(path);
  const QualityStats stats = quality_stats(mesh, nworst);
  if (args.has("json")) {
    std::printf("%s\n", quality_json(stats).c_str());
    return 0;
  }
  std::printf("%s: %d hexes, %d vertices\n", path.c_str(), stats.nhexes, stats.nverts);
  const QualitySummary q = summarize(stats);
  std::printf("%s", quality_table({{"", q}}).c_str());
  std::printf("histogram of scaled Jacobian:\n%s", histogram_text(q).c_str());
  if (!stats.worst.empty()) {
    std::printf("worst hexes:");
    for (int h : stats.worst) std::printf(" %d (%.4f)", h + 1, stats.sj[h]);
    std::printf("\n");
  }
  if (stats.inverted > 0 && mesh_is_mirrored(mesh))
    std::printf("note: a mirrored mesh: %d of %d hexes are inverted only because their vertices are listed in\n"
                "the mirror order; 'hexframe convert --reorient %s OUT' renumbers them without moving a vertex\n",
                mirrored_hexes(mesh), mesh.nhexes(), path.c_str());
  return 0;
}

}  // namespace hexframe::cli
