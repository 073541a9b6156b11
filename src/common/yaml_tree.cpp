#include "exorehab/common/yaml_tree.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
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

namespace {

// Length of the UTF-8 sequence that starts with `lead` (0 for a byte that cannot start one),
// and the smallest code point such a sequence may carry (anything below is overlong).
struct Utf8Lead {
  int length;
  std::uint32_t smallest;
};

Utf8Lead utf8Lead(unsigned char lead) {
  if (lead < 0x80) return {1, 0};
  if ((lead & 0xE0) == 0xC0) return {2, 0x80};
  if ((lead & 0xF0) == 0xE0) return {3, 0x800};
  if ((lead & 0xF8) == 0xF0) return {4, 0x10000};
  return {0, 0};
}

constexpr std::uint32_t kLargestCodePoint = 0x10FFFF;
constexpr std::uint32_t kFirstSurrogate = 0xD800;
constexpr std::uint32_t kLastSurrogate = 0xDFFF;
constexpr unsigned char kFirstPrintable = 0x20;  // below: C0 control characters
constexpr unsigned char kDelete = 0x7F;

// Why the UTF-8 sequence at text[i] is not printable ("" when it is); `length` its length.
std::string utf8Fault(std::string_view text, std::size_t i, int& length) {
  const auto lead = static_cast<unsigned char>(text[i]);
  const Utf8Lead form = utf8Lead(lead);
  length = std::max(form.length, 1);
  if (form.length == 1) {
    return (lead < kFirstPrintable || lead == kDelete) ? "a control character" : "";
  }
  if (form.length == 0 || i + form.length > text.size()) return "malformed UTF-8";
  std::uint32_t code = lead & (0x7F >> form.length);
  for (int k = 1; k < form.length; ++k) {
    const auto next = static_cast<unsigned char>(text[i + k]);
    if ((next & 0xC0) != 0x80) return "malformed UTF-8";
    code = (code << 6) | (next & 0x3F);
  }
  if (code < form.smallest || code > kLargestCodePoint ||
      (code >= kFirstSurrogate && code <= kLastSurrogate)) {
    return "malformed UTF-8";
  }
  return "";
}

}  // namespace

std::string printableText(std::string_view text, const std::string& what) {
  const std::string value = trimmed(text);
  for (std::size_t i = 0; i < value.size();) {
    int length = 1;
    const std::string fault = utf8Fault(value, i, length);
    if (!fault.empty()) {
      throw std::invalid_argument(what + ": expected printable UTF-8 text, got " + fault +
                                  " at byte " + std::to_string(i));
    }
    i += static_cast<std::size_t>(length);
  }
  return value;
}

std::string yamlQuoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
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
