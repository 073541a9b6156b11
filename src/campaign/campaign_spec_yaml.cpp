// The campaign spec's YAML: parsing with validation, and the dump with every key explicit.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "exorehab/campaign/campaign_spec.hpp"
#include "exorehab/common/yaml_tree.hpp"

namespace exorehab::campaign {
namespace {

// Keys of a distribution written as a map ({uniform: [a, b]}, {choice: [...]}, {fixed: v}).
constexpr const char* kUniform = "uniform";
constexpr const char* kChoice = "choice";
constexpr const char* kFixed = "fixed";

std::string quoted(const std::string& key) {
  return "campaign spec: '" + key + "'";
}

const CampaignParameter* findParameter(const std::string& key) {
  for (const CampaignParameter& p : campaignParameterTable()) {
    if (key == p.key) return &p;
  }
  return nullptr;
}

double numberValue(const CampaignParameter& p, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw std::invalid_argument(quoted(key) + ": expected a number");
  const double value = common::parseFiniteNumber(node.Scalar(), quoted(key));
  common::checkInRange(quoted(key), value, p.lower, p.upper, false, p.unit);
  if (p.integer && std::floor(value) != value) {
    throw std::invalid_argument(quoted(key) + ": expected a whole number, got " + node.Scalar());
  }
  return value;
}

std::string wordValue(const CampaignParameter& p, const YAML::Node& node, const std::string& key) {
  const std::string word = node.IsScalar() ? common::trimmed(node.Scalar()) : "";
  if (std::find(p.words.begin(), p.words.end(), word) == p.words.end()) {
    std::string allowed;
    for (const std::string& w : p.words) {
      if (!allowed.empty()) allowed += ", ";
      allowed += w;
    }
    throw std::invalid_argument(quoted(key) + ": expected one of " + allowed + ", got '" +
                                (node.IsScalar() ? node.Scalar() : std::string("a list")) + "'");
  }
  return word;
}

void addValue(const CampaignParameter& p, const YAML::Node& node, const std::string& key,
              Distribution& d) {
  if (p.words.empty()) {
    d.numbers.push_back(numberValue(p, node, key));
  } else {
    d.words.push_back(wordValue(p, node, key));
  }
}

Distribution parseDistributionMap(const CampaignParameter& p, const YAML::Node& node,
                                  const std::string& key) {
  if (node.size() != 1) {
    throw std::invalid_argument(quoted(key) + ": expected a value, {uniform: [low, high]}, " +
                                "{choice: [a, b, ...]} or {fixed: value}");
  }
  const std::string kind = common::keyName(node.begin()->first, quoted(key));
  const YAML::Node body = node.begin()->second;
  const std::string where = key + "." + kind;
  Distribution d;
  if (kind == kFixed) {
    addValue(p, body, where, d);
  } else if (kind == kUniform) {
    if (!p.words.empty()) throw std::invalid_argument(quoted(key) + ": a word cannot be uniform");
    if (!body.IsSequence() || body.size() != 2) {
      throw std::invalid_argument(quoted(where) + ": expected [low, high]");
    }
    d.kind = Distribution::Kind::uniform;
    addValue(p, body[0], where, d);
    addValue(p, body[1], where, d);
    if (d.numbers[0] > d.numbers[1]) {
      throw std::invalid_argument(quoted(where) + ": low " + body[0].Scalar() + " is above high " +
                                  body[1].Scalar());
    }
  } else if (kind == kChoice) {
    if (!body.IsSequence() || body.size() == 0) {
      throw std::invalid_argument(quoted(where) + ": expected a non-empty list");
    }
    d.kind = Distribution::Kind::choice;
    for (const YAML::Node& item : body) addValue(p, item, where, d);
  } else {
    throw std::invalid_argument(quoted(key) + ": unknown distribution '" + kind +
                                "' (uniform, choice or fixed)");
  }
  return d;
}

Distribution parseDistribution(const CampaignParameter& p, const YAML::Node& node,
                               const std::string& key) {
  if (node.IsMap()) return parseDistributionMap(p, node, key);
  Distribution d;
  addValue(p, node, key, d);
  return d;
}

Distribution defaultDistribution(const CampaignParameter& p) {
  return parseDistribution(p, YAML::Load(p.default_text), p.key);
}

int wholeNumber(const YAML::Node& node, const std::string& key, double lower, double upper) {
  if (!node.IsScalar()) throw std::invalid_argument(quoted(key) + ": expected a whole number");
  const double value = common::parseFiniteNumber(node.Scalar(), quoted(key));
  common::checkInRange(quoted(key), value, lower, upper, false, "");
  if (std::floor(value) != value) {
    throw std::invalid_argument(quoted(key) + ": expected a whole number, got " + node.Scalar());
  }
  return static_cast<int>(value);
}

std::vector<control::Strategy> parseStrategies(const YAML::Node& node) {
  if (!node.IsSequence() || node.size() == 0) {
    throw std::invalid_argument(quoted("strategies") + ": expected a list such as [op, tr]");
  }
  std::vector<control::Strategy> strategies;
  for (const YAML::Node& item : node) {
    const std::string word = item.IsScalar() ? common::trimmed(item.Scalar()) : "";
    control::Strategy s = control::Strategy::online_planning;
    if (word == "tr") {
      s = control::Strategy::time_rescaling;
    } else if (word != "op") {
      throw std::invalid_argument(quoted("strategies") + ": expected op or tr, got '" + word + "'");
    }
    if (std::find(strategies.begin(), strategies.end(), s) != strategies.end()) {
      throw std::invalid_argument(quoted("strategies") + ": '" + word + "' appears twice");
    }
    strategies.push_back(s);
  }
  return strategies;
}

std::string scalarText(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) throw std::invalid_argument(quoted(key) + ": expected a text");
  return common::printableText(node.Scalar(), quoted(key));
}

// The keys that are not distributions.
bool parseTopLevel(const std::string& key, const YAML::Node& node, CampaignSpec& spec) {
  if (key == "name") {
    spec.name = scalarText(node, key);
  } else if (key == "cases") {
    spec.cases = wholeNumber(node, key, 1, 1e7);
  } else if (key == "seed") {
    spec.seed = static_cast<std::uint64_t>(wholeNumber(node, key, 0, 2147483647.0));
  } else if (key == "steps") {
    spec.steps = wholeNumber(node, key, 1, 1000);
  } else if (key == "strategies") {
    spec.strategies = parseStrategies(node);
  } else if (key == "configs.controller") {
    spec.controller_config = scalarText(node, key);
  } else if (key == "configs.simulator") {
    spec.simulator_config = scalarText(node, key);
  } else if (key == "configs.model") {
    spec.model_config = scalarText(node, key);
  } else if (key == "configs.gait") {
    spec.gait_config = scalarText(node, key);
  } else {
    return false;
  }
  return true;
}

void checkRelations(const CampaignSpec& spec) {
  for (const auto& [key, d] : spec.parameters) {
    if (key != "push.step" && key != "faults.ground.bump_step") continue;
    for (const double step : d.numbers) {
      if (step >= spec.steps) {
        throw std::invalid_argument(quoted(key) + ": step " + common::formatNumber(step) +
                                    " is not among the walk's " + std::to_string(spec.steps) +
                                    " steps (0.." + std::to_string(spec.steps - 1) + ")");
      }
    }
  }
}

// Whether `key` is a section of drawable keys (e.g. "patient", "faults", "faults.sensor").
bool isSection(const std::string& key) {
  const std::string prefix = key + ".";
  for (const CampaignParameter& p : campaignParameterTable()) {
    if (std::string(p.key).rfind(prefix, 0) == 0) return true;
  }
  return false;
}

// Walks the document: distributions are maps with one of the three kind keys, so the tree is
// walked by hand instead of leaf by leaf.
void parseNode(const YAML::Node& node, const std::string& prefix, CampaignSpec& spec) {
  for (const auto& item : node) {
    const std::string name =
        common::keyName(item.first, prefix.empty() ? "campaign spec" : quoted(prefix));
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const YAML::Node& value = item.second;
    if (!value.IsDefined() || value.IsNull()) {
      throw std::invalid_argument(quoted(key) + " has no value");
    }
    if (parseTopLevel(key, value, spec)) continue;
    if (const CampaignParameter* p = findParameter(key)) {
      for (auto& [k, d] : spec.parameters) {
        if (k == key) d = parseDistribution(*p, value, key);
      }
      continue;
    }
    if (value.IsMap() && (key == "configs" || isSection(key))) {
      parseNode(value, key, spec);
      continue;
    }
    throw std::invalid_argument("campaign spec: unknown key '" + key + "'");
  }
}

std::string distributionText(const Distribution& d) {
  auto value = [&](std::size_t i) {
    return d.isWord() ? d.words[i] : common::formatNumber(d.numbers[i]);
  };
  const std::size_t n = d.isWord() ? d.words.size() : d.numbers.size();
  if (d.kind == Distribution::Kind::fixed) return value(0);
  std::string list;
  for (std::size_t i = 0; i < n; ++i) list += (i ? ", " : "") + value(i);
  return std::string("{") + (d.kind == Distribution::Kind::uniform ? kUniform : kChoice) + ": [" +
         list + "]}";
}

}  // namespace

CampaignSpec parseCampaignSpec(const std::string& yaml_text) {
  const YAML::Node root = common::parseYaml(yaml_text, "campaign spec");
  CampaignSpec spec;
  for (const CampaignParameter& p : campaignParameterTable()) {
    spec.parameters.emplace_back(p.key, defaultDistribution(p));
  }
  if (root.IsNull()) return spec;
  if (!root.IsMap()) throw std::invalid_argument("campaign spec: expected a YAML map");
  parseNode(root, "", spec);
  checkRelations(spec);
  return spec;
}

CampaignSpec loadCampaignSpec(const std::string& path) {
  const std::string text = common::readTextFile(path, "campaign spec");
  try {
    return parseCampaignSpec(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string campaignSpecToYaml(const CampaignSpec& spec) {
  std::string out = "name: " + common::yamlQuoted(spec.name) + "\n";
  out += "cases: " + std::to_string(spec.cases) + "\n";
  out += "seed: " + std::to_string(spec.seed) + "\n";
  out += "steps: " + std::to_string(spec.steps) + "\n";
  out += "strategies: [";
  for (std::size_t i = 0; i < spec.strategies.size(); ++i) {
    out += (i ? ", " : "") + std::string(control::toString(spec.strategies[i]));
  }
  out += "]\nconfigs:\n";
  out += "  controller: " + common::yamlQuoted(spec.controller_config) + "\n";
  out += "  simulator: " + common::yamlQuoted(spec.simulator_config) + "\n";
  out += "  model: " + common::yamlQuoted(spec.model_config) + "\n";
  out += "  gait: " + common::yamlQuoted(spec.gait_config) + "\n";
  std::vector<std::string> open;  // the sections the previous key was in
  for (const CampaignParameter& p : campaignParameterTable()) {
    const std::string key = p.key;
    std::vector<std::string> sections;
    for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1))
      sections.push_back(key.substr(0, dot));
    std::size_t shared = 0;
    while (shared < open.size() && shared < sections.size() && open[shared] == sections[shared])
      ++shared;
    for (std::size_t level = shared; level < sections.size(); ++level) {
      const std::string& section = sections[level];
      out += std::string(2 * level, ' ') + section.substr(section.rfind('.') + 1) + ":\n";
    }
    open = sections;
    for (const auto& [k, d] : spec.parameters) {
      if (k != key) continue;
      std::string line = std::string(2 * sections.size(), ' ') + key.substr(key.rfind('.') + 1) +
                         ": " + distributionText(d);
      line.resize(std::max<std::size_t>(line.size() + 1, 44), ' ');
      out += line + "# " + (p.unit[0] ? std::string("[") + p.unit + "] " : "") + p.meaning + "\n";
    }
  }
  return out;
}

}  // namespace exorehab::campaign
