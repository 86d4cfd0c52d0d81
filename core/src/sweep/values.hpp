// The syntax of sweep values, shared by the spec's parts (values.cpp, resources.cpp, spec.cpp):
// splitting at top-level commas, range(), YAML quoting and flow text; and the spec's `resources`
// map. Internal to the sweep code.
#pragma once

#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/sweep/spec.hpp"

namespace skillab::sweep::detail {

/// A location that names the override text (for errors about a command-line value).
SourceLoc at_override(const std::string& text);
/// `s` without leading and trailing white space.
std::string trim(const std::string& s);
/// Splits at commas outside brackets, braces, parentheses and quotes.
std::vector<std::string> split_top_level(const std::string& s);
/// Parses a finite number; `integral`: written without '.', 'e' or 'E'.
bool parse_number(const std::string& s, double& out, bool& integral);
/// `name(args)` → args, when the text has that form.
bool call_form(const std::string& v, const std::string& name, std::string& args);
/// The values of range(args); `where` names the override in errors.
std::vector<std::string> expand_range(const std::string& args, const std::string& where);
/// Escapes a string as a YAML double-quoted scalar.
std::string yaml_quote(const std::string& s);
/// A config node as one line of YAML flow text.
std::string flow_text(const ConfigNode& n);
/// The `resources` map of a spec (Slurm), unknown keys rejected (resources.cpp).
Resources resources_from(const ConfigNode& n);

}  // namespace skillab::sweep::detail
