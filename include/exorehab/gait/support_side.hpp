// Which foot carries the body, as the gait names it (docs/design.md, "Gait").
#pragma once

namespace exorehab::gait {

/// Which foot carries the body in a single-support phase.
enum class SupportSide { left, right };

}  // namespace exorehab::gait
