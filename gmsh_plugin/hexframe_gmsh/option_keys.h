// Options as a flat JSON object, for the C ABI and so the Python keywords.
// Names and values are hexframe's option registry's
// (hexframe/optimize/option_registry.h): keys are the option names in
// keyword spelling ("time_limit"; "-" and "_" are alike), values its texts.
//
// parse_flat_json(text): a JSON object whose values are numbers, strings,
//   booleans or null (no nesting), as (key, value text) pairs in order;
//   true/false become "1"/"0", null pairs are left out.
//   Throws hexframe::Error "options:byte N: cause" on malformed text.
// set_json_options(options, text): parse_flat_json, then the registry's
//   set_option for each pair (keyword spelling in unknown-name messages).
//   Throws hexframe::Error; *unknown_name (if given) says whether the
//   refused pair had an unknown name rather than a bad value.
// Cost: linear in the text.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hexframe/optimize/options.h"

namespace hexframe::gmsh {

std::vector<std::pair<std::string, std::string>> parse_flat_json(const std::string& text);

void set_json_options(Options& options, const std::string& text, bool* unknown_name = nullptr);

}  // namespace hexframe::gmsh
