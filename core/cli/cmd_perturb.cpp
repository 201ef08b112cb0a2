// hexframe perturb IN -o OUT --amount R --seed S
#include "args.h"
#include "commands.h"
#include "hexframe/api.h"
#include "outputs.h"
#include "signals.h"

namespace hexframe::cli {

const char* const kPerturbHelp =
    "usage: hexframe perturb IN -o OUT --amount R [--seed S]\n"
    "\n"
    "The test protocol of the local-frame paper: moves every interior vertex by a\n"
    "random offset (uniform direction, uniform length up to R times the vertex's\n"
    "mean incident edge length); boundary and locked vertices stay. The same seed\n"
    "gives the same mesh on every platform.\n"
    "\n"
    "  -o, --output OUT  output file       --amount R  relative size (required, >= 0)\n"
    "  --seed S          random seed (default 1)\n"
    "  --msh-version V, --binary, --ascii, --in-place   as for convert\n";

int cmd_perturb(const std::vector<std::string>& argv) {
  Args args(argv, {"binary", "ascii", "in-place"}, {"output", "amount", "seed", "msh-version"},
            {{'o', "output"}});
  if (args.positional().size() != 1) throw UsageError("expects exactly one input file");
  if (!args.has("output")) throw UsageError("needs an output file: -o OUT");
  if (!args.has("amount")) throw UsageError("needs --amount R");
  const double amount = args.get_double("amount", 0);
  if (amount < 0) throw UsageError("--amount must be >= 0");
  const int seed = args.get_int("seed", 1);
  const WriteOptions w = write_options(args);
  const std::string& in = args.positional()[0];
  check_outputs(in, args.get("output"), "", args.has("in-place"));
  set_phase("reading " + in);
  HexMesh mesh = read_mesh(in);
  check_elements_carried(mesh, args.get("output"), false);
  perturb(mesh, amount, static_cast<unsigned>(seed));
  write_outputs(mesh, args.get("output"), w);
  return 0;
}

}  // namespace hexframe::cli
