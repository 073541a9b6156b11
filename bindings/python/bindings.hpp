// The Python module `exorehab` (pybind11): one define*() per part, each in its own file, and the
// conversions they share. The bindings call the library functions the command line calls
// (io/run_setup.hpp, io/plan_json.hpp, sim/walk_runner.hpp, campaign/campaign_runner.hpp), so
// that Python and `exorehab <cmd>` give the same numbers for the same inputs.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "exorehab/io/run_setup.hpp"

namespace exorehab::python {

namespace py = pybind11;

/// The planner: exorehab.plan(), exorehab.Plan, exorehab.answer_plan_line().
void definePlanner(py::module_& m);
/// exorehab.generate_model(), exorehab.Model, exorehab.nominal_gait(), exorehab.Gait.
void defineModelAndGait(py::module_& m);
/// exorehab.walk(), exorehab.WalkRun and exorehab.Simulation (reset() / step()).
void defineWalk(py::module_& m);
/// exorehab.run_campaign().
void defineCampaign(py::module_& m);

/// A JSON value as the Python object json.loads() makes of its text (numbers bit-exact: the
/// text is in shortest round-trip form).
py::object toPython(const nlohmann::ordered_json& value);

/// A 1-D float64 array of `values`.
py::array_t<double> toArray(const std::vector<double>& values);

/// A numpy array of Python str objects (dtype str) of `words`.
py::array toWordArray(const std::vector<std::string>& words);

/// The keyword options shared by exorehab.walk() and exorehab.Simulation: the flags of
/// `exorehab walk` under their Python names (README, "Python module").
io::WalkSetupOptions walkSetupOptions(const py::kwargs& options);

/// The walk of `strategy`, `pace` and the keyword options, as `exorehab walk` builds it.
sim::WalkSetup walkSetup(const std::string& strategy, const std::string& pace,
                         const py::kwargs& options);

}  // namespace exorehab::python
