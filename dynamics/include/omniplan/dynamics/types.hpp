#pragma once
// Fixed-size linear-algebra types used in every per-state evaluation (no heap allocation).
#include <Eigen/Core>

namespace omniplan {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

}  // namespace omniplan
