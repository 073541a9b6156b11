// The atomic file writer under its former name, io::writeFileAtomically; it lives in the base
// module common/ (exorehab/common/atomic_file.hpp), which new code includes directly.
#pragma once

#include "exorehab/common/atomic_file.hpp"

namespace exorehab::io {

using common::writeFileAtomically;

}  // namespace exorehab::io
