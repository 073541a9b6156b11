// The YAML table engine under its former private name, io::detail (for the readers that still
// include "io/yaml_tree.hpp"); it lives in the base module common/
// (exorehab/common/yaml_tree.hpp), which new code includes directly.
#pragma once

#include "exorehab/common/yaml_tree.hpp"

namespace exorehab::io::detail {

using common::checkInRange;
using common::forEachLeaf;
using common::formatNumber;
using common::parseFiniteNumber;
using common::parseYaml;
using common::readTextFile;
using common::trimmed;

}  // namespace exorehab::io::detail
