// Scenario files: TOML text <-> Scenario. Reading is strict: a syntax error names the file,
// line and column; an unknown key, a wrong type or a value out of range names the key and its
// line. Keys left out take the built-in paper scenario's values.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "unstuck/forager.hpp"

namespace unstuck {

/// The scenario as a commented TOML document; numbers in shortest round-trip form.
std::string scenario_to_toml(const Scenario& scenario);

/// Parses and validates a scenario (validation = constructing a ForagerModel). `source` names
/// the text in messages. Throws InvalidInput "source:line:column: key: what was expected".
Scenario scenario_from_toml(std::string_view text, const std::string& source);

/// Reads a scenario file (`-`: standard input; input_file.hpp says what else is accepted) of at
/// most kMaxScenarioBytes; throws InvalidInput naming the file.
Scenario load_scenario(const std::filesystem::path& path);

/// Shortest text that reads back as exactly the same double.
std::string format_double(double value);

}  // namespace unstuck
