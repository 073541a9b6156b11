// Model parameters: the YAML file and the compiled defaults agree, every key is reachable from
// the file and the command line, and each bad configuration is rejected naming its parameter.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>

#include "exorehab/io/model_config.hpp"
#include "exorehab/model/model_layout.hpp"
#include "exorehab/model/model_parameters.hpp"
#include "exorehab/model/standing_posture.hpp"

namespace {

using exorehab::model::ModelParameters;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Expects `f` to throw std::invalid_argument whose message contains `needle`.
template <typename F>
void expectRejected(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message '" << e.what() << "' does not name '" << needle << "'";
  }
}

// Validation of defaults with one YAML override.
void validateWithYaml(const std::string& yaml) {
  ModelParameters p;
  exorehab::io::applyModelYaml(yaml, p);
  exorehab::model::validate(p);
}

TEST(ModelParameters, DefaultYamlEqualsCompiledDefaults) {
  ModelParameters compiled;
  ModelParameters from_file;
  // Start from a perturbed object so that a key missing from the file is detected too.
  for (auto& entry : exorehab::model::parameterTable(from_file)) {
    if (auto* const* d = std::get_if<double*>(&entry.value))
      **d = -12345.0;
    else
      *std::get<int*>(entry.value) = -12345;
  }
  exorehab::io::applyModelYamlFile(exorehab::io::defaultModelConfigPath(), from_file);
  for (const auto& entry : exorehab::model::parameterTable(compiled)) {
    EXPECT_EQ(exorehab::model::getParameter(from_file, entry.key),
              exorehab::model::getParameter(compiled, entry.key))
        << entry.key << " differs between configs/model.yaml and the compiled defaults";
  }
  EXPECT_NO_THROW(exorehab::model::validate(from_file));
}

TEST(ModelParameters, EveryYamlNumberHasAUnitComment) {
  std::istringstream lines(readFile(exorehab::io::defaultModelConfigPath()));
  std::string line;
  int numbers = 0;
  while (std::getline(lines, line)) {
    const auto colon = line.find(':');
    if (line.empty() || line.find_first_not_of(' ') == std::string::npos ||
        line[line.find_first_not_of(' ')] == '#' || colon == std::string::npos) {
      continue;
    }
    const auto value_start = line.find_first_not_of(' ', colon + 1);
    if (value_start == std::string::npos || line[value_start] == '#') continue;  // a map
    ++numbers;
    const auto comment = line.find('#');
    ASSERT_NE(comment, std::string::npos) << "no comment: " << line;
    EXPECT_NE(line.find('[', comment), std::string::npos) << "no [unit]: " << line;
  }
  ModelParameters p;
  EXPECT_EQ(numbers, static_cast<int>(exorehab::model::parameterTable(p).size()));
}

TEST(ModelParameters, DefaultExoskeletonMassIs74_8Kg) {
  const auto layout = exorehab::model::computeLayout(ModelParameters{});
  EXPECT_NEAR(layout.exoskeleton_mass, 74.8, 1e-9);
  EXPECT_NEAR(layout.patient_mass, 75.0, 1e-9);
}

TEST(ModelParameters, SetAndGetEveryKey) {
  ModelParameters p;
  for (const auto& entry : exorehab::model::parameterTable(p)) {
    const double value = 0.5 * (entry.lower + entry.upper);
    const double whole = std::holds_alternative<int*>(entry.value) ? std::round(value) : value;
    exorehab::model::setParameter(p, entry.key, whole);
    EXPECT_EQ(exorehab::model::getParameter(p, entry.key), whole) << entry.key;
  }
}

TEST(ModelParameters, CommandLineOverride) {
  ModelParameters p;
  exorehab::io::applyParameterOverride("patient.mass=82.5", p);
  exorehab::io::applyParameterOverride(" joints.knee.upper_deg = 95 ", p);
  exorehab::io::applyParameterOverride("simulation.njmax=400", p);
  EXPECT_EQ(p.patient.mass, 82.5);
  EXPECT_EQ(p.joints.knee.upper_deg, 95.0);
  EXPECT_EQ(p.simulation.njmax, 400);
  EXPECT_NO_THROW(exorehab::model::validate(p));
}

TEST(ModelParameters, PartialYamlKeepsOtherValues) {
  ModelParameters p;
  exorehab::io::applyModelYaml("patient:\n  height: 1.62  # [m]\n", p);
  EXPECT_EQ(p.patient.height, 1.62);
  EXPECT_EQ(p.patient.mass, ModelParameters{}.patient.mass);
}

TEST(ModelParameters, RejectsNegativeMass) {
  expectRejected([] { validateWithYaml("exo:\n  thigh:\n    mass: -1.0\n"); }, "exo.thigh.mass");
  expectRejected([] { validateWithYaml("exo:\n  sole:\n    mass: -0.5\n"); }, "exo.sole.mass");
}

TEST(ModelParameters, RejectsPatientHeightOutside140To210) {
  expectRejected([] { validateWithYaml("patient:\n  height: 1.39\n"); }, "patient.height");
  expectRejected([] { validateWithYaml("patient:\n  height: 2.11\n"); }, "patient.height");
  EXPECT_NO_THROW(validateWithYaml("patient:\n  height: 1.40\n"));
  EXPECT_NO_THROW(validateWithYaml("patient:\n  height: 2.10\n"));
}

TEST(ModelParameters, RejectsInsanePatientMass) {
  expectRejected([] { validateWithYaml("patient:\n  mass: 10\n"); }, "patient.mass");
  expectRejected([] { validateWithYaml("patient:\n  mass: 400\n"); }, "patient.mass");
  expectRejected([] { validateWithYaml("patient:\n  mass: -75\n"); }, "patient.mass");
}

TEST(ModelParameters, RejectsJointRangeWithMinAboveMax) {
  expectRejected(
      [] { validateWithYaml("joints:\n  knee:\n    lower_deg: 50\n    upper_deg: 40\n"); },
      "joints.knee.lower_deg");
  expectRejected(
      [] {
        validateWithYaml("joints:\n  ankle_inversion:\n    lower_deg: 10\n    upper_deg: -10\n");
      },
      "joints.ankle_inversion");
}

TEST(ModelParameters, RejectsUnknownKey) {
  expectRejected([] { validateWithYaml("patient:\n  weight: 75\n"); }, "patient.weight");
  expectRejected([] { validateWithYaml("exo:\n  pelvis:\n    mas: 24\n"); }, "exo.pelvis.mas");
  expectRejected(
      [] {
        ModelParameters p;
        exorehab::io::applyParameterOverride("joints.elbow.upper_deg=10", p);
      },
      "joints.elbow.upper_deg");
}

TEST(ModelParameters, RejectsNonNumbers) {
  expectRejected([] { validateWithYaml("patient:\n  mass: heavy\n"); }, "patient.mass");
  expectRejected([] { validateWithYaml("patient:\n  mass: 75kg\n"); }, "patient.mass");
  expectRejected([] { validateWithYaml("patient:\n  mass: [75]\n"); }, "patient.mass");
  expectRejected([] { validateWithYaml("patient:\n  mass:\n"); }, "patient.mass");
  expectRejected([] { validateWithYaml("patient:\n  mass: .nan\n"); }, "patient.mass");
  expectRejected(
      [] {
        ModelParameters p;
        exorehab::io::applyParameterOverride("patient.height=tall", p);
      },
      "patient.height");
  expectRejected([] { validateWithYaml("simulation:\n  njmax: 10.5\n"); }, "simulation.njmax");
}

TEST(ModelParameters, RejectsMalformedOverride) {
  expectRejected(
      [] {
        ModelParameters p;
        exorehab::io::applyParameterOverride("patient.mass", p);
      },
      "patient.mass");
}

TEST(ModelParameters, RejectsInconsistentGeometryAndInertia) {
  expectRejected([] { validateWithYaml("exo:\n  sole:\n    back: 0.35\n"); }, "exo.sole.back");
  expectRejected([] { validateWithYaml("exo:\n  foot:\n    ixx: 0.5\n"); }, "exo.foot");
  expectRejected([] { validateWithYaml("anthropometry:\n  thigh:\n    mass_fraction: 0.2\n"); },
                 "mass_fraction");
  expectRejected([] { validateWithYaml("simulation:\n  timestep: 0\n"); }, "simulation.timestep");
}

TEST(ModelParameters, RejectsUnreachableStandingPosture) {
  expectRejected(
      [] {
        ModelParameters p;
        p.standing.knee_flexion_deg = 40.0;
        p.joints.ankle_flexion.upper_deg = 5.0;
        (void)exorehab::model::standingConfiguration(p);
      },
      "standing.");
  expectRejected([] { validateWithYaml("standing:\n  knee_flexion_deg: -5\n"); },
                 "standing.knee_flexion_deg");
}

TEST(ModelParameters, MissingFileIsReported) {
  expectRejected([] { (void)exorehab::io::loadModelParameters("/nonexistent/model.yaml"); },
                 "/nonexistent/model.yaml");
}

}  // namespace
