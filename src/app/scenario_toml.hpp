// Scenario files: TOML text <-> Scenario. Reading is strict: a syntax error names the file,
// line and column; an unknown key, a wrong type or a value out of range names the key and its
// line. Keys left out take the built-in paper scenario's values.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>
#include <string_view>

#include "unstuck/forager.hpp"

namespace unstuck {

/// The scenario as a commented TOML document; numbers in shortest round-trip form.
std::string scenario_to_toml(const Scenario& scenario);

/// The scenario's [detectors.stasis], [detectors.cycle], [detectors.gate] and
/// [detectors.recurrence] tables, as scenario_to_toml writes them.
std::string detectors_to_toml(const DetectorParams& detectors);

/// Parses and validates a scenario (validation = constructing a ForagerModel). `source` names
/// the text in messages. Throws InvalidInput "source:line:column: key: what was expected".
/// A key or table the text leaves out keeps the built-in paper scenario's value; `defaults`, if
/// given, receives those keys (a whole table left out as its name), in the file's order of
/// sections: what `unstuck scenario --check` shows, so a file cut short is not taken in silence.
Scenario scenario_from_toml(std::string_view text, const std::string& source,
                            std::vector<std::string>* defaults = nullptr);

/// `base` with settings "KEY=VALUE" applied in order (the CLI's `--set`; a later setting of a
/// key wins). KEY is a dotted key as in a scenario file: `dt`, `body.k_v`,
/// `detectors.gate.tau_sigma`, or an item of a list of tables by its index from 0,
/// `arena.patches[0].size`, `network.neurons[2].time_constant`. VALUE is a TOML value: a number,
/// true or false, a quoted string, or a list (`arena.barriers=[]`,
/// `arena.barriers[0].from=[1, 2]`); a bare word that is none of these (`network.synapses[0].from=LSI`) is a
/// string; a table is refused (set its keys one at a time). The result is read and checked by
/// the same reader as a file, so a setting meets the same checks as the key in a file. Throws
/// InvalidInput "FLAG KEY=VALUE: key: what was expected", FLAG being `flag`, with no file line
/// (none was written).
Scenario apply_settings(const Scenario& base, std::span<const std::string> settings,
                        std::string_view flag = "--set");

/// Reads a scenario file (`-`: standard input; input_file.hpp says what else is accepted) of at
/// most kMaxScenarioBytes; throws InvalidInput naming the file.
Scenario load_scenario(const std::filesystem::path& path,
                       std::vector<std::string>* defaults = nullptr);

/// Shortest text that reads back as exactly the same double.
std::string format_double(double value);

}  // namespace unstuck
