#pragma once
/// `trailbed check`: what a YAML file of the bed is (a scenario, a sweep or
/// a tuning file) and whether it is good, before anything runs.

#include <string>

namespace trail::batch {

enum class FileKind {
  kScenario,  ///< a scenario (anything without `parameters`)
  kSweep,     ///< `parameters` and `scenario`
  kTuning,    ///< `parameters` and `scenarios`
  kVary,      ///< `vary`: a data set's varied keys (`trailbed dataset --vary`)
};

/// The kind of the file at `path` (a scenario when it cannot be read).
FileKind KindOf(const std::string& path);

/// Loads `path` as its kind does, a sweep's or tuning file's generated
/// scenarios included (written and read in a scratch folder, removed);
/// returns a line saying what it is ("scenario 'x', with 1 included",
/// "sweep of 12 scenarios"). Throws common::InputError for a bad file.
std::string CheckFile(const std::string& path);

}  // namespace trail::batch
