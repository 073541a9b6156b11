// The patient's landing rule against its condition written out here: the patient's progress at
// the path's end, the granted progress late and not over, the swing sole carrying its share.
#include <gtest/gtest.h>

#include <cmath>

#include "exorehab/control/patient_landing.hpp"

namespace {

using namespace exorehab::control;

TEST(PatientLanding, CountsOnlyWhenThePatientIsDoneLateAndTheSoleCarriesItsShare) {
  const PatientLandingConfig c;  // 0.9 of the path, half the force
  EXPECT_TRUE(patientLanded(c, 1.0, 0.95, 700.0, 700.0)) << "half the weight each";
  EXPECT_TRUE(patientLanded(c, 1.0, 0.9, 900.0, 500.0));
  EXPECT_FALSE(patientLanded(c, 0.999, 0.95, 900.0, 500.0)) << "the patient is still swinging";
  EXPECT_FALSE(patientLanded(c, 1.0, 0.89, 900.0, 500.0)) << "too early in the granted path";
  EXPECT_FALSE(patientLanded(c, 1.0, 1.0, 900.0, 500.0)) << "the path is over: a plain landing";
  EXPECT_FALSE(patientLanded(c, 1.0, 0.95, 690.0, 710.0)) << "less than half the force";
  EXPECT_FALSE(patientLanded(c, 1.0, 0.95, -15.0, -20.0)) << "both soles in the air (offsets)";
  EXPECT_FALSE(patientLanded(c, 1.0, std::nan(""), 900.0, 500.0)) << "no path share";
  EXPECT_FALSE(patientLanded(c, 1.0, 0.95, std::nan(""), 500.0)) << "no force";
  PatientLandingConfig off = c;
  off.enabled = false;
  EXPECT_FALSE(patientLanded(off, 1.0, 0.95, 900.0, 500.0)) << "disabled";
  PatientLandingConfig quarter = c;
  quarter.min_load_share = 0.25;
  EXPECT_TRUE(patientLanded(quarter, 1.0, 0.95, 400.0, 1000.0)) << "400 N of 1400 N: 29 %";
  EXPECT_FALSE(patientLanded(quarter, 1.0, 0.95, 300.0, 1100.0)) << "300 N of 1400 N: 21 %";
}

}  // namespace
