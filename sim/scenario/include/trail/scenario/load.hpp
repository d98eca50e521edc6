#pragma once
/// Scenario files: strict YAML (unknown keys, wrong types and out-of-range
/// values are errors that name the file, the line, the key and the allowed
/// values), includes, the embedded default scenario and the generated
/// reference of every key.

#include <cstdint>
#include <string>

#include "trail/common/validation.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::scenario {

using specs::Scenario;

/// Parses YAML text; `source` names it in error messages. An `include`
/// is read relative to `source`'s folder. Throws common::InputError.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source);
/// Reads and parses a scenario file. `include: BASE.yaml` (a path relative
/// to the including file, or a list of them, later ones overriding earlier
/// ones) makes the file an override of its bases: maps merge key by key,
/// any other value (a number, a list) replaces the base's.
Scenario LoadScenario(const std::string& path);
/// The scenario file with its includes merged, as YAML text (prop meshes
/// as absolute paths): what a generated override needs to change one item
/// of a list it inherits. Throws common::InputError like LoadScenario.
std::string ResolvedScenarioYaml(const std::string& path);
/// World `seed` of the file's population as a suite runs it: the file with
/// `seed`, `world.seed` and `population.first_seed` set to `seed` (a
/// population of one), named NAME.wSEED. Throws common::InputError like
/// LoadScenario.
Scenario LoadPopulationWorld(const std::string& path, std::uint64_t seed);

/// docs/scenario-reference.md: every key with its type, default, unit and
/// allowed values, generated from the structs and their validation.
std::string ScenarioReference();
/// The embedded default scenario (a copy of scenarios/default.yaml).
Scenario DefaultScenario();
/// Text of the embedded default scenario.
const std::string& DefaultScenarioText();

}  // namespace trail::scenario
