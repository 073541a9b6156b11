// The model generator and the nominal gait in Python: exorehab.generate_model() (as
// `exorehab model`) and exorehab.nominal_gait() (as `exorehab gait`), their results as numpy
// arrays.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "exorehab/gait/gait_csv.hpp"
#include "exorehab/gait/gait_model.hpp"
#include "exorehab/model/mjcf.hpp"
#include "exorehab/model/model_summary.hpp"

namespace exorehab::python {
namespace {

struct Model {
  model::ModelParameters parameters;
  std::string mjcf;
};

std::vector<std::string> overrides(const py::object& value) {
  if (value.is_none()) return {};
  if (py::isinstance<py::str>(value)) return {value.cast<std::string>()};
  return value.cast<std::vector<std::string>>();
}

Model generateModel(const std::string& config, std::optional<double> mass,
                    std::optional<double> height, const py::object& set) {
  Model result;
  result.parameters = io::loadModelParameters(config, mass, height, overrides(set));
  result.mjcf = model::generateMjcf(result.parameters);
  (void)model::loadMjcfString(result.mjcf);  // it compiles, as `exorehab model` checks
  return result;
}

py::dict summaryDict(const model::ModelSummary& s) {
  py::dict d;
  d["total_mass_kg"] = s.total_mass;
  d["exoskeleton_mass_kg"] = s.exoskeleton_mass;
  d["patient_mass_kg"] = s.patient_mass;
  d["com_m"] = Eigen::Vector3d(s.com);
  d["exoskeleton_com_m"] = Eigen::Vector3d(s.exoskeleton_com);
  d["pelvis_height_m"] = s.pelvis_height;
  d["thigh_length_m"] = s.thigh_length;
  d["shank_length_m"] = s.shank_length;
  d["patient_thigh_length_m"] = s.patient_thigh_length;
  d["patient_shank_length_m"] = s.patient_shank_length;
  d["patient_foot_length_m"] = s.patient_foot_length;
  d["hip_to_shoulder_length_m"] = s.hip_to_shoulder_length;
  d["step_width_m"] = s.step_width;
  return d;
}

// The gait's samples as columns (the rows of `exorehab gait`'s CSV, at full precision).
py::dict gaitArrays(const gait::NominalGait& gait) {
  const int n = gait.sampleCount();
  std::vector<double> time(static_cast<std::size_t>(n));
  std::vector<std::string> phase, support;
  Eigen::VectorXi step(n);
  Eigen::MatrixX3d com(n, 3), left(n, 3), right(n, 3);
  Eigen::MatrixX2d cop(n, 2);
  Eigen::Matrix<double, Eigen::Dynamic, 12> joints(n, 12);
  for (int k = 0; k < n; ++k) {
    const gait::GaitSample s = gait::gaitSample(gait, k);
    time[static_cast<std::size_t>(k)] = s.time;
    phase.emplace_back(s.single_support ? "ss" : "ds");
    support.emplace_back(s.single_support ? gait::toString(s.support) : "both");
    step(k) = s.step;
    com.row(k) = s.com.transpose();
    cop.row(k) = s.cop.transpose();
    left.row(k) = s.left_foot.transpose();
    right.row(k) = s.right_foot.transpose();
    joints.row(k) = s.joints.transpose();
  }
  py::dict d;
  d["time"] = toArray(time);
  d["phase"] = toWordArray(phase);
  d["support"] = toWordArray(support);
  d["step"] = step;
  d["com"] = com;
  d["cop"] = cop;
  d["left_foot"] = left;
  d["right_foot"] = right;
  d["joints"] = joints;
  return d;
}

py::list stepList(const gait::NominalGait& gait) {
  py::list steps;
  for (const gait::StepGait& s : gait.steps()) {
    py::dict d;
    d["index"] = s.index;
    d["support"] = gait::toString(s.support);
    d["take_off_s"] = s.take_off;
    d["touch_down_s"] = s.touch_down;
    d["path_length_rad"] = s.swing_path.length();
    d["support_sole_m"] = Eigen::Vector3d(s.support_sole);
    d["start"] = Eigen::Vector4d(s.start.x.position, s.start.y.position, s.start.x.velocity,
                                 s.start.y.velocity);
    d["goal"] =
        Eigen::Vector4d(s.goal.x.position, s.goal.y.position, s.goal.x.velocity, s.goal.y.velocity);
    d["polygon_m"] =
        Eigen::Vector4d(s.polygon.x_min, s.polygon.x_max, s.polygon.y_min, s.polygon.y_max);
    steps.append(d);
  }
  return steps;
}

std::shared_ptr<gait::NominalGait> nominalGait(const io::GaitSetupOptions& gait_options,
                                               const std::string& model_config,
                                               std::optional<double> mass,
                                               std::optional<double> height) {
  const gait::GaitParameters parameters = io::buildGaitParameters(gait_options);
  const model::ModelParameters model = io::loadModelParameters(model_config, mass, height, {});
  return std::make_shared<gait::NominalGait>(gait::buildNominalGait(parameters, model));
}

constexpr const char* kModelDoc =
    R"(Generates the patient-exoskeleton MuJoCo model (MJCF), as `exorehab model`.

  config   model YAML to start from (default: configs/model.yaml)
  mass     patient body mass [kg] (patient.mass)
  height   patient height [m] (patient.height)
  set      model `key=value` overrides, applied last, in order (e.g. "exo.sole.friction=0.8")
Returns a Model (its MJCF compiles). ValueError names a bad key or value. Cost: a few ms.)";

constexpr const char* kGaitDoc =
    R"(Computes the nominal gait (footsteps, LIP CoM, swing, whole-body IK), as
`exorehab gait`.

  config          gait YAML (default: configs/gait.yaml)
  model_config    model YAML (default: configs/model.yaml); mass [kg], height [m]: the patient
  steps           footsteps.steps; step_length [m] footsteps.step_length
  single_support  [s] timing.single_support; double_support [s] timing.double_support
  set             gait `key=value` overrides, applied last (e.g. "swing.clearance=0.04")
Returns a Gait. Cost: one IK per sample, about 0.3 s for 10 steps.)";

void defineModel(py::module_& m) {
  py::class_<Model>(m, "Model", "A generated patient-exoskeleton model (exorehab.generate_model).")
      .def_readonly("mjcf", &Model::mjcf, "the MJCF text (what `exorehab model -o FILE` writes)")
      .def_property_readonly(
          "mass", [](const Model& x) { return x.parameters.patient.mass; },
          "patient body mass [kg]")
      .def_property_readonly(
          "height", [](const Model& x) { return x.parameters.patient.height; },
          "patient height [m]")
      .def(
          "summary",
          [](const Model& x) { return summaryDict(model::summarizeModel(x.parameters)); },
          "Masses [kg], CoM [m] and lengths [m] at the standing posture (the summary `exorehab "
          "model` prints), keys with their unit. Cost: one compilation.")
      .def(
          "write",
          [](const Model& x, const std::string& path) {
            model::writeMjcfFile(x.parameters, path);
            (void)model::loadMjcfFile(path);
          },
          py::arg("path"), "Writes the MJCF to `path` atomically and checks that it compiles.");

  m.def("generate_model", &generateModel, kModelDoc, py::kw_only(), py::arg("config") = "",
        py::arg("mass") = py::none(), py::arg("height") = py::none(), py::arg("set") = py::none());
}

void defineGait(py::module_& m) {
  py::class_<gait::NominalGait, std::shared_ptr<gait::NominalGait>>(
      m, "Gait", "The nominal gait sampled at its rate (exorehab.nominal_gait).")
      .def_property_readonly("samples", &gaitArrays,
                             "dict of the samples (the columns of `exorehab gait`'s CSV at full "
                             "precision): time [s], phase ('ss'|'ds'), support "
                             "('left'|'right'|'both'), step, com (n, 3) [m] (planned), cop (n, 2) "
                             "[m], left_foot, right_foot (n, 3) [m] (sole frames), joints (n, 12) "
                             "[rad] in joint_names order")
      .def_property_readonly(
          "joint_names", [](const gait::NominalGait&) { return gait::jointNames(); },
          "the 12 joints, left leg first")
      .def_property_readonly(
          "configurations",
          [](const gait::NominalGait& g) {
            return Eigen::MatrixXd(g.configurations().transpose());
          },
          "(n, 19) whole-body configurations: pelvis position [m], quaternion (w, x, y, z), "
          "12 joints [rad]")
      .def_property_readonly(
          "velocities",
          [](const gait::NominalGait& g) { return Eigen::MatrixXd(g.velocities().transpose()); },
          "(n, 18) velocities: pelvis linear [m/s] and angular [rad/s], 12 joints [rad/s]")
      .def_property_readonly("steps", &stepList,
                             "one dict per step: index, support, take_off_s, touch_down_s, "
                             "path_length_rad (L_max), support_sole_m, start and goal (LIP "
                             "states [cx, cy, vx, vy] in the support-sole frame [m, m/s]), "
                             "polygon_m")
      .def_property_readonly("duration", &gait::NominalGait::duration, "T_f [s]")
      .def_property_readonly("sample_period", &gait::NominalGait::samplePeriod, "[s]")
      .def_property_readonly("lateral_spacing", &gait::NominalGait::lateralSpacing, "[m]")
      .def_property_readonly(
          "com_height", [](const gait::NominalGait& g) { return g.com().height(); }, "c_z [m]")
      .def_property_readonly(
          "omega", [](const gait::NominalGait& g) { return g.com().omega(); },
          "LIP natural frequency [rad/s]")
      .def_property_readonly(
          "ik",
          [](const gait::NominalGait& g) {
            const gait::IkStatistics& ik = g.ikStatistics();
            py::dict d;
            d["max_task_error"] = ik.max_task_error;
            d["max_com_error_m"] = ik.max_com_error;
            d["max_iterations"] = ik.max_iterations;
            d["mean_iterations"] = ik.mean_iterations;
            return d;
          },
          "IK quality: largest task error [m, rad], largest CoM error [m], iterations")
      .def(
          "write_csv",
          [](const gait::NominalGait& g, const std::string& path) {
            gait::writeGaitCsvFile(g, path);
          },
          py::arg("path"), "Writes the CSV of `exorehab gait` to `path`, atomically.");

  m.def(
      "nominal_gait",
      [](const std::string& config, const std::string& model_config, std::optional<int> steps,
         std::optional<double> step_length, std::optional<double> single_support,
         std::optional<double> double_support, std::optional<double> mass,
         std::optional<double> height, const py::object& set) {
        io::GaitSetupOptions options;
        options.config = config;
        options.steps = steps;
        options.step_length = step_length;
        options.single_support = single_support;
        options.double_support = double_support;
        options.overrides = overrides(set);
        return nominalGait(options, model_config, mass, height);
      },
      kGaitDoc, py::kw_only(), py::arg("config") = "", py::arg("model_config") = "",
      py::arg("steps") = py::none(), py::arg("step_length") = py::none(),
      py::arg("single_support") = py::none(), py::arg("double_support") = py::none(),
      py::arg("mass") = py::none(), py::arg("height") = py::none(), py::arg("set") = py::none());
}

}  // namespace

void defineModelAndGait(py::module_& m) {
  defineModel(m);
  defineGait(m);
}

}  // namespace exorehab::python
