// The controller's WalkReference from the nominal gait (offline, configuration time).
#pragma once

#include "exorehab/control/walk_reference.hpp"
#include "exorehab/gait/nominal_gait.hpp"

namespace exorehab::sim {

/// Samples the nominal gait (joints, CoM, CoP, pelvis at the gait's period) and copies its
/// phases and single-support steps (swing paths, LIP boundary states, polygons) into the plain
/// data the controller consumes. Allocates. Cost: O(samples).
control::WalkReference makeWalkReference(const gait::NominalGait& gait);

}  // namespace exorehab::sim
