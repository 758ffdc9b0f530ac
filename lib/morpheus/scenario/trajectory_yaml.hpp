// Reading the scenario's `trajectory` section (README "Scenario schema", trajectory keys), kept
// apart from scenario.cpp: the segment types, attitude types and pressing of
// control/trajectory.hpp are parsed and validated here, once, at load.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// An attitude given as `quaternion: [w, x, y, z]` (unit within 1e-6) or `rpy: [3]` rad
// (R_z(yaw) R_y(pitch) R_x(roll)) in the map `r`; identity when neither is present.
Eigen::Matrix3d readAttitude(MapReader& r);

// The `trajectory` section (required with controller.type: geometric, an error otherwise).
void readTrajectory(MapReader& top, Scenario& s);

// The trajectory's rows of the scenario key table.
std::vector<KeySpec> trajectoryKeys();

}  // namespace morpheus
