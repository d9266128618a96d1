#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace rayfarm::cli {

// After CLI11 refused a command line, names what the user mistyped and the nearest real flag or
// verb, with the edit distance the SDL errors use (common/scene/suggest.h):
// "unknown option '--wdith'; did you mean '--width'?", "unknown command 'rendr'; did you mean
// 'render'?". CLI11's own words ("The following arguments were not expected", "A subcommand is
// required") name neither. Empty when the refusal was not about an unknown word.
std::optional<std::string> DescribeUnknownWord(CLI::App& app);

}  // namespace rayfarm::cli
