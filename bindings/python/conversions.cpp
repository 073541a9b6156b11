// Conversions shared by the bindings: JSON to Python, vectors to numpy, the walk's keyword
// options to io::WalkSetupOptions.
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string_view>

#include "bindings.hpp"

namespace exorehab::python {
namespace {

// The keyword options of exorehab.walk() and exorehab.Simulation, with their `exorehab walk`
// flags: --steps, --mass, ... (dashes become underscores).
constexpr std::array<std::string_view, 15> kWalkOptionNames = {
    "steps",          "mass",      "height",      "plant_mass",   "plant_height", "help_force",
    "planning_start", "config",    "gait_config", "model_config", "sim_config",   "set",
    "seed",           "noiseless", "step_push"};

// A list of strings, or of sequences of numbers joined by commas (the flag's text; Python's
// str() of a float reads back bit-exact).
std::vector<std::string> stringList(const py::handle& value, const std::string& name) {
  std::vector<std::string> items;
  if (py::isinstance<py::str>(value)) return {value.cast<std::string>()};
  for (const py::handle item : value) {
    if (py::isinstance<py::str>(item)) {
      items.push_back(item.cast<std::string>());
      continue;
    }
    if (!py::isinstance<py::sequence>(item)) {
      throw std::invalid_argument(name + ": expected strings or sequences of numbers, got " +
                                  std::string(py::str(py::type::of(item))));
    }
    std::string text;
    for (const py::handle number : item) {
      if (!text.empty()) text += ',';
      text += std::string(py::str(number));
    }
    items.push_back(text);
  }
  return items;
}

template <typename T>
std::optional<T> optionalValue(const py::kwargs& options, const char* name) {
  if (!options.contains(name) || options[name].is_none()) return std::nullopt;
  try {
    return options[name].cast<T>();
  } catch (const py::cast_error&) {
    throw std::invalid_argument(std::string(name) + ": expected a " +
                                (std::is_integral_v<T> ? "whole number" : "number") + ", got " +
                                std::string(py::repr(options[name])));
  }
}

std::string text(const py::kwargs& options, const char* name) {
  if (!options.contains(name) || options[name].is_none()) return {};
  return py::str(options[name]);
}

}  // namespace

py::object toPython(const nlohmann::ordered_json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

py::array_t<double> toArray(const std::vector<double>& values) {
  py::array_t<double> array(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), array.mutable_data());
  return array;
}

py::array toWordArray(const std::vector<std::string>& words) {
  return py::module_::import("numpy").attr("array")(py::cast(words), py::arg("dtype") = "str");
}

io::WalkSetupOptions walkSetupOptions(const py::kwargs& options) {
  for (const auto& item : options) {
    const std::string name = py::str(item.first);
    if (std::find(kWalkOptionNames.begin(), kWalkOptionNames.end(), name) ==
        kWalkOptionNames.end()) {
      std::string known;
      for (std::string_view k : kWalkOptionNames) {
        if (!known.empty()) known += ", ";
        known += k;
      }
      throw std::invalid_argument("unknown walk option '" + name + "' (known: " + known + ")");
    }
  }
  io::WalkSetupOptions setup;
  setup.steps = optionalValue<int>(options, "steps");
  setup.mass = optionalValue<double>(options, "mass");
  setup.height = optionalValue<double>(options, "height");
  setup.plant_mass = optionalValue<double>(options, "plant_mass");
  setup.plant_height = optionalValue<double>(options, "plant_height");
  setup.help_force = optionalValue<double>(options, "help_force");
  setup.seed = optionalValue<std::uint64_t>(options, "seed");
  setup.planning_start = text(options, "planning_start");
  if (!setup.planning_start.empty() && setup.planning_start != "estimated" &&
      setup.planning_start != "previous") {
    throw std::invalid_argument("planning_start: expected 'estimated' or 'previous', got '" +
                                setup.planning_start + "'");
  }
  if (setup.steps && (*setup.steps < 1 || *setup.steps > io::kMaxWalkSteps)) {
    throw std::invalid_argument("steps: expected 1.." + std::to_string(io::kMaxWalkSteps) +
                                ", got " + std::to_string(*setup.steps));
  }
  setup.config = text(options, "config");
  setup.gait_config = text(options, "gait_config");
  setup.model_config = text(options, "model_config");
  setup.sim_config = text(options, "sim_config");
  if (options.contains("set")) setup.overrides = stringList(options["set"], "set");
  if (options.contains("step_push"))
    setup.step_pushes = stringList(options["step_push"], "step_push");
  if (options.contains("noiseless")) setup.noiseless = options["noiseless"].cast<bool>();
  return setup;
}

sim::WalkSetup walkSetup(const std::string& strategy, const std::string& pace,
                         const py::kwargs& options) {
  sim::WalkSetup setup = io::buildWalkSetup(walkSetupOptions(options), strategy);
  setup.pace = sim::parsePace(pace);
  setup.keep_log = true;
  return setup;
}

}  // namespace exorehab::python
