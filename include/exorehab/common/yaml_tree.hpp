// The YAML table engine shared by every configuration reader (controller, model, simulator,
// gait, campaign spec): one walk over nested maps into dotted keys, one number reader, one file
// reader, so that all of them word their messages alike. Part of the base module common/, which
// every module may use: it includes no other module. Configuration time only: allocates and
// throws std::invalid_argument.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <string_view>

namespace exorehab::common {

/// `text` without leading and trailing white space.
std::string trimmed(std::string_view text);

/// `text` trimmed, when it is printable UTF-8: no control characters (bytes below 0x20 or 0x7f,
/// so no NUL, tab or line break inside) and no malformed or overlong UTF-8 sequence. Such a
/// text survives YAML, JSON and CSV unchanged. Throws std::invalid_argument "<what>: expected
/// printable UTF-8 text, got <reason> at byte <i>".
std::string printableText(std::string_view text, const std::string& what);

/// `text` as a YAML double-quoted scalar that reads back as the same text; `text` must be
/// printable (printableText), so only the quote and the backslash need escaping.
std::string yamlQuoted(std::string_view text);

/// Shortest text that reads back as the same double ("nan" if it cannot be written).
std::string formatNumber(double value);

/// The finite number written in `text` (surrounding space allowed, nothing else). Throws
/// std::invalid_argument "<what>: '<text>' is not a number".
double parseFiniteNumber(std::string_view text, const std::string& what);

/// Throws std::invalid_argument "<name>: <value> is outside [lower, upper] [unit]" ("(" when
/// the lower bound is exclusive; no unit when `unit` is empty) unless value is finite and in
/// the range.
void checkInRange(const std::string& name, double value, double lower, double upper,
                  bool lower_exclusive, std::string_view unit);

/// The name a map key gives: its text when it is a scalar. A key that is a list, a map or empty
/// (e.g. `? [a, b]` or a bare `:`) throws std::invalid_argument "<where>: a key must be a name,
/// got a list, a map or nothing", where `where` names the map it is in.
std::string keyName(const YAML::Node& key, std::string_view where);

/// The YAML document `text`. Throws std::invalid_argument "<configuration>: malformed YAML: ...".
YAML::Node parseYaml(std::string_view text, std::string_view configuration);

/// The whole file at `path`. Throws std::invalid_argument "<configuration>: cannot read '<path>'".
std::string readTextFile(const std::string& path, std::string_view configuration);

/// Calls leaf(key, node) for every value of `root` that is not a map, with the keys of the maps
/// above it joined by '.', in document order (e.g. "admittance_x.kp"). An empty document has no
/// leaves. Throws std::invalid_argument "<subject> '<key>' has no value" for an empty value and
/// "<configuration>: expected a YAML map" when the document is not a map.
void forEachLeaf(const YAML::Node& root, std::string_view configuration, std::string_view subject,
                 const std::function<void(const std::string& key, const YAML::Node& node)>& leaf);

}  // namespace exorehab::common
