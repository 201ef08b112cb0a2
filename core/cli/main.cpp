// hexframe: the command-line front end. Parses the subcommand, catches once,
// prints one line on error and maps it to the exit code.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "args.h"
#include "commands.h"
#include "hexframe/api.h"
#include "hexframe/util/huge_pages.h"
#include "signals.h"

namespace {

const char* const kMainHelp =
    "hexframe: untangle and improve hexahedral meshes (vertices move, connectivity never changes)\n"
    "\n"
    "usage: hexframe COMMAND [options]\n"
    "\n"
    "commands:\n"
    "  optimize IN -o OUT   make every hex valid and well shaped (the main job)\n"
    "  quality FILE         scaled-Jacobian statistics (Verdict), --json for machines\n"
    "  convert IN OUT       rewrite a mesh in another format or MSH version\n"
    "  perturb IN -o OUT    move interior vertices at random (the paper's test protocol)\n"
    "\n"
    "formats: Gmsh .msh (2.2, 4.0 read, 4.1; ASCII and binary), MEDIT .mesh, legacy VTK .vtk\n"
    "         (ASCII and BINARY), VTK XML .vtu, Abaqus .inp, Exodus II .exo/.e\n"
    "exit codes: 0 success, 2 bad input, usage or an output that cannot be written, 3 inverted\n"
    "hexes remain, 4 out of memory, 130 interrupted (nothing written); see docs/RELIABILITY.md\n"
    "\n"
    "'hexframe COMMAND --help' describes a command; 'hexframe --version' prints the version.\n";

// `text` with every run of more than 1000 non-blank characters cut to its
// first 80 and "...": messages echo arguments and input, which may be
// megabytes long (the readers cut what they quote to 40; paths and
// ordinary values are far shorter than 1000).
std::string cut_long_words(const std::string& text) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ') ++j;
    if (j - i > 1000) out.append(text, i, 80).append("...");
    else out.append(text, i, j - i);
    if (j < text.size()) out += ' ';
    i = j + 1;
  }
  return out;
}

struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  const char* help;
};

const Command kCommands[] = {{"quality", hexframe::cli::cmd_quality, hexframe::cli::kQualityHelp},
                             {"convert", hexframe::cli::cmd_convert, hexframe::cli::kConvertHelp},
                             {"optimize", hexframe::cli::cmd_optimize, hexframe::cli::kOptimizeHelp},
                             {"perturb", hexframe::cli::cmd_perturb, hexframe::cli::kPerturbHelp}};

// Runs command `c` on its arguments (--help anywhere prints its help); the
// one place its errors are caught, printed on one line and mapped to the
// exit code.
int run_command(const Command& c, const std::vector<std::string>& rest) {
  using namespace hexframe::cli;
  for (const auto& a : rest)
    if (a == "--help" || a == "-h") {
      std::fputs(c.help, stdout);
      return 0;
    }
  try {
    return c.run(rest);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "hexframe %s: %s (see 'hexframe %s --help')\n", c.name,
                 cut_long_words(e.what()).c_str(), c.name);
    return 2;
  } catch (const hexframe::Error& e) {
    std::fprintf(stderr, "hexframe: %s\n", cut_long_words(e.what()).c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    // the AtomicFile destructors have removed any temporary by now
    std::fprintf(stderr, "hexframe: out of memory while %s\n", phase().c_str());
    return kExitOutOfMemory;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexframe: %s\n", e.what());
    return 2;
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hexframe::cli;
  hexframe::set_batch_heap_policy();  // util/huge_pages.h
  install_signal_handlers();          // signals.h: no temporary left, 130 = nothing written
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(kMainHelp, stderr);
    return 2;
  }
  const std::string cmd = args[0];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    if (cmd == "help" && args.size() > 1) args = {args[1], "--help"};
    else {
      std::fputs(kMainHelp, stdout);
      return 0;
    }
  }
  if (cmd == "--version" || cmd == "-V") {
    std::printf("hexframe %s\n", hexframe::version());
    return 0;
  }
  for (const Command& c : kCommands)
    if (args[0] == c.name) return run_command(c, std::vector<std::string>(args.begin() + 1, args.end()));
  std::fprintf(stderr, "hexframe: unknown command '%s' (see 'hexframe --help')\n",
               cut_long_words(args[0]).c_str());
  return 2;
}
