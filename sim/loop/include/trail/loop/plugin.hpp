#pragma once
/// Loading a scenario's robot software plugin (`robot_software.plugin`;
/// trail/robot/plugin.hpp is the plugin's side).

#include <memory>

#include "trail/loop/robot_software_factory.hpp"
#include "trail/robot/robot_software.hpp"
#include "trail/specs/scenario.hpp"

namespace trail::loop {

/// The plugin's robot software for `scenario` with the rig's calibration:
/// the library loaded, its interface checked against this build's, its
/// software made from the scenario's config and checked to run on the
/// sensor of `tracker.kind`. Throws common::InputError naming the library
/// (and the key) when it cannot be loaded, lacks a symbol, was built for
/// another interface, throws while it is made, or runs on another sensor.
/// What it throws later (in Step, Reset, ...) comes out as a
/// std::runtime_error naming the library and the call.
std::unique_ptr<robot::RobotSoftware> LoadPlugin(const specs::Scenario& scenario, const RigCalibration& calibration);

}  // namespace trail::loop
