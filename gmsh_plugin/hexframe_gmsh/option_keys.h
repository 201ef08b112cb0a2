// Options by name: the one mapping from keyword to hexframe::Options field,
// shared by the CLI's flags (--alpha 10 -> "alpha"), the C ABI's JSON object
// and the Python keywords.
//
// set_option(options, key, value): value is the text of a number, a boolean
//   (true/false/1/0) or a string; keys are the Options field names
//   (method, boundary = features|corners|fixed, feature_angle_deg,
//   w_orthogonality, w_straightness, w_align, alpha, beta, w_regularization,
//   max_iter, untangle_max_iter, polish_max_iter, max_boundary_deviation,
//   time_limit_s, threads). Throws hexframe::Error naming the key on an
//   unknown key or a value that does not parse.
// parse_flat_json(text): a JSON object whose values are numbers, strings,
//   booleans or null (no nesting), as (key, value text) pairs in order.
//   Throws hexframe::Error "options: byte N: cause" on malformed text.
// Cost: linear in the text.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hexframe/optimize/options.h"

namespace hexframe::gmsh {

void set_option(Options& options, const std::string& key, const std::string& value);

std::vector<std::pair<std::string, std::string>> parse_flat_json(const std::string& text);

// The keys set_option accepts, for --help texts and errors.
const std::vector<std::string>& option_keys();

}  // namespace hexframe::gmsh
