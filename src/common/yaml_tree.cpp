#include "exorehab/common/yaml_tree.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace exorehab::common {

std::string keyName(const YAML::Node& key, std::string_view where) {
  if (!key.IsScalar()) {
    throw std::invalid_argument(std::string(where) +
                                ": a key must be a name, got a list, a map or nothing");
  }
  return key.Scalar();
}

namespace {

void walk(const YAML::Node& node, const std::string& prefix, std::string_view subject,
          const std::function<void(const std::string&, const YAML::Node&)>& leaf) {
  if (node.IsNull()) {
    throw std::invalid_argument(std::string(subject) + " '" + prefix + "' has no value");
  }
  if (!node.IsMap()) {
    leaf(prefix, node);
    return;
  }
  for (const auto& item : node) {
    const std::string key = keyName(item.first, std::string(subject) + " '" + prefix + "'");
    walk(item.second, prefix + "." + key, subject, leaf);
  }
}

}  // namespace

std::string trimmed(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(first, last - first + 1));
}

std::string formatNumber(double value) {
  std::array<char, 32> buffer{};
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (error != std::errc()) return "nan";
  return std::string(buffer.data(), end);
}

double parseFiniteNumber(std::string_view text, const std::string& what) {
  const std::string value = trimmed(text);
  double result = 0.0;
  const char* begin = value.data();
  const char* end = value.data() + value.size();
  const auto [ptr, error] = std::from_chars(begin, end, result);
  if (value.empty() || error != std::errc() || ptr != end || !std::isfinite(result)) {
    throw std::invalid_argument(what + ": '" + value + "' is not a number");
  }
  return result;
}

void checkInRange(const std::string& name, double value, double lower, double upper,
                  bool lower_exclusive, std::string_view unit) {
  const bool above = lower_exclusive ? value > lower : value >= lower;
  if (std::isfinite(value) && above && value <= upper) return;
  std::string message = name + ": " + formatNumber(value) + " is outside " +
                        (lower_exclusive ? "(" : "[") + formatNumber(lower) + ", " +
                        formatNumber(upper) + "]";
  if (!unit.empty()) message += " [" + std::string(unit) + "]";
  throw std::invalid_argument(message);
}

YAML::Node parseYaml(std::string_view text, std::string_view configuration) {
  try {
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string(configuration) + ": malformed YAML: " + e.what());
  }
}

std::string readTextFile(const std::string& path, std::string_view configuration) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(std::string(configuration) + ": cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void forEachLeaf(const YAML::Node& root, std::string_view configuration, std::string_view subject,
                 const std::function<void(const std::string&, const YAML::Node&)>& leaf) {
  if (root.IsNull()) return;  // an empty document
  if (!root.IsMap()) {
    throw std::invalid_argument(std::string(configuration) + ": expected a YAML map");
  }
  for (const auto& item : root) {
    walk(item.second, keyName(item.first, configuration), subject, leaf);
  }
}

}  // namespace exorehab::common
