#pragma once
// The uncertainty box of issue 14's example block: every tolerance non-zero (header-only).
#include "omniplan/dynamics/parameter_uncertainty.hpp"

namespace omniplan::test {

inline ParameterUncertainty everyToleranceBox() {
  ParameterUncertainty u;
  u.mass = 0.1;
  u.com_height = 0.02;
  u.com_offset = 0.01;
  u.yaw_inertia = 0.1;
  u.motor_c1 = 0.05;
  u.motor_c2 = 0.1;
  return u;
}

}  // namespace omniplan::test
