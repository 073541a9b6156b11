// Configuration steps shared by the subcommands (io/run_setup.hpp decides how a YAML file, the
// command-line patient and `key=value` overrides combine), and the --shard option.
#pragma once

#include <string>
#include <utility>

#include "exorehab/io/run_setup.hpp"

namespace exorehab::apps {

using io::loadGaitParametersOrDefault;
using io::loadModelParameters;

/// "I/N" with 0 <= I < N (the --shard option of campaign and map). Throws
/// std::invalid_argument "--shard: expected I/N ...".
std::pair<int, int> parseShard(const std::string& text);

}  // namespace exorehab::apps
