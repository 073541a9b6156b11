// The Python module `exorehab`: the planner, the model generator and the nominal gait, walks
// (whole, or stepped by the caller) and campaigns. README, "Python module", shows each in use.
#include "bindings.hpp"

PYBIND11_MODULE(exorehab, m) {
  m.doc() =
      "exorehab: patient-driven balance planning for a self-balanced lower-limb exoskeleton.\n\n"
      "plan(), Plan, answer_plan_line(): the online planner (Problem 1);\n"
      "generate_model(), Model; nominal_gait(), Gait: the plant's model and the nominal gait;\n"
      "walk(), WalkRun: one walk as `exorehab walk`; Simulation: a walk stepped by the caller\n"
      "(reset() / step(), the patient's pace ratio or joint torques each tick);\n"
      "run_campaign(): a campaign spec as `exorehab campaign`.\n"
      "SI units everywhere; each function's docstring names them.";
  m.attr("__version__") = EXOREHAB_VERSION;
  exorehab::python::definePlanner(m);
  exorehab::python::defineModelAndGait(m);
  exorehab::python::defineWalk(m);
  exorehab::python::defineCampaign(m);
}
