#pragma once
// Shared by the OMPL-stage tests: states with given margins and controls written into OMPL's types.
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include "kinodynamic_ompl.hpp"

namespace omniplan::test {

// A state at `s` that the propagator produced with margins `margins` (time 0).
inline ompl::base::State* makeState(const kinodynamic_ompl::Problem& p, const PlanarState& s,
                                    const MotionMargins& margins) {
  ompl::base::State* state = p.si->allocState();
  kinodynamic_ompl::writePlanar(state, s);
  kinodynamic_ompl::writeMargins(state, margins);
  kinodynamic_ompl::setElapsedTime(state, 0);
  return state;
}

inline void setControl(ompl::control::Control* control, const Vec3& U) {
  double* u = control->as<ompl::control::RealVectorControlSpace::ControlType>()->values;
  for (int i = 0; i < 3; ++i) u[i] = U(i);
}

}  // namespace omniplan::test
