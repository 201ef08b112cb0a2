// The hexframe subcommands. Each takes the arguments after its name and
// returns the process exit code: 0 success, 2 bad input, usage or an output
// that cannot be written, 3 (optimize) inverted hexes remain; main() maps
// std::bad_alloc to 4 and signals.h exits 130 (docs/RELIABILITY.md). Each
// throws UsageError / Error for main() to print as one line.
#pragma once

#include <string>
#include <vector>

#include "args.h"
#include "hexframe/api.h"

namespace hexframe::cli {

int cmd_quality(const std::vector<std::string>& args);
int cmd_convert(const std::vector<std::string>& args);
int cmd_optimize(const std::vector<std::string>& args);
int cmd_perturb(const std::vector<std::string>& args);

extern const char* const kQualityHelp;
extern const char* const kConvertHelp;
extern const char* const kOptimizeHelp;
extern const char* const kPerturbHelp;

// --msh-version / --binary / --ascii as WriteOptions (convert, optimize, perturb).
// Refuses to write onto the input file (unless in_place), naming both.
WriteOptions write_options(const Args& args);
void check_not_input(const std::string& input, const std::string& output, bool in_place);

}  // namespace hexframe::cli
