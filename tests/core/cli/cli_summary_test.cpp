// What `hexframe optimize` prints is what it wrote: the summary table's
// output column and the closing message agree with --report's output
// section and with `hexframe quality` of the written file (issue 23: a
// summary that disagreed with the file).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "cli_support.h"

namespace hexframe::test {
namespace {

// The output column (the last number) of the summary row `label`.
double table_output(const std::string& text, const std::string& label) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("  " + label) != 0) continue;
    const std::size_t at = line.find_last_of(' ');
    return std::strtod(line.c_str() + at + 1, nullptr);
  }
  return std::nan("");
}

TEST(CliSummary, TableReportAndFileAgree) {
  TempDir dir;
  Grid g = grid(5);
  perturb_interior(g, 5, 0.45);
  const std::string in = dir.file("in.mesh"), out = dir.file("out.mesh"), rep = dir.file("r.json");
  write_text(in, medit(g.pts, g.hexes));
  ASSERT_GT(quality(in).inverted, 0) << "the perturbation must invert some hexes";
  const CliResult r = cli("optimize " + quoted(in) + " -o " + quoted(out) + " --report " + quoted(rep));
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string report = read_text(rep);
  const Quality file = quality(out);
  ASSERT_EQ(file.code, 0);
  for (const std::string key : {"min_sj", "avg_sj", "inverted", "min_edge_ratio", "collapsed", "max_condition"})
    EXPECT_EQ(json_number(report, key, "\"output\""), json_number(file.json, key)) << key;
  const double min_sj = json_number(file.json, "min_sj");
  EXPECT_NEAR(table_output(r.output, "min scaled Jac."), min_sj, 0.5e-4 + 1e-12);
  EXPECT_NEAR(table_output(r.output, "mean scaled Jac."), json_number(file.json, "avg_sj"), 0.5e-4 + 1e-12);
  EXPECT_EQ(table_output(r.output, "inverted (<= 0)"), file.inverted);
  EXPECT_EQ(table_output(r.output, "collapsed (< 1e-3)"), json_number(file.json, "collapsed"));
  char expected[64];
  std::snprintf(expected, sizeof expected, "-> %.3f, inverted", min_sj);
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hexframe::test
