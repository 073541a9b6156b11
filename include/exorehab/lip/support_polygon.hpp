// The support polygon U of the Linear Inverted Pendulum (docs/design.md, "LIP and DCM"): the
// rectangle the centre of pressure must stay in. The planner, the controller and the gait share
// it; it lives here, with the pendulum, so that the gait needs no planner to describe a sole.
#pragma once

namespace exorehab::lip {

/// The support polygon U of eq. (3): a rectangle in the support-sole frame [m].
struct SupportPolygon {
  double x_min = 0.0;
  double x_max = 0.0;
  double y_min = 0.0;
  double y_max = 0.0;
};

}  // namespace exorehab::lip
