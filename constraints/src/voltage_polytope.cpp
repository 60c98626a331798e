#include "omniplan/constraints/voltage_polytope.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace omniplan {

Eigen::Matrix<double, VoltagePolytope::kMaxRows, 1> VoltagePolytope::rowValues(
    const Vec3& U) const {
  Eigen::Matrix<double, kMaxRows, 1> values = Eigen::Matrix<double, kMaxRows, 1>::Zero();
  for (int r = 0; r < rows; ++r) values(r) = normals.row(r).dot(U) - offsets(r);
  return values;
}

double VoltagePolytope::margin(const Vec3& U) const {
  double m = std::numeric_limits<double>::infinity();
  for (int r = 0; r < rows; ++r) m = std::min(m, normals.row(r).dot(U) - offsets(r));
  return m;
}

double VoltagePolytope::slack(const Vec3& U) const {
  double s = voltage_limit - U.cwiseAbs().maxCoeff();
  for (int r = 0; r < rows; ++r) s = std::min(s, normals.row(r).dot(U) - offsets(r));
  return s;
}

bool VoltagePolytope::vertexCentroid(Vec3& U) const {
  Vec3 sum = Vec3::Zero();
  const int vertices = forEachVertex([&](const Vec3& point) { sum += point; });
  if (vertices == 0) return false;
  U = sum / vertices;
  return slack(U) >= -1e-9 * std::max(1.0, voltage_limit);
}

double VoltagePolytope::bestWorstMargin() const {
  // Variables z = (U, s). Constraints a_kᵀ z ≤ b_k: s − G_rU ≤ −h_r, ±U_j ≤ U_max.
  constexpr int kMaxConstraints = kMaxPlanes;
  const int total = rows + 6;
  Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxConstraints, 4> A(total, 4);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxConstraints, 1> b(total);
  A.setZero();
  for (int r = 0; r < rows; ++r) {
    A.row(r) << -normals.row(r), 1.0;
    b(r) = -offsets(r);
  }
  for (int j = 0; j < 3; ++j) {
    A(rows + 2 * j, j) = 1;
    A(rows + 2 * j + 1, j) = -1;
    b(rows + 2 * j) = b(rows + 2 * j + 1) = voltage_limit;
  }
  const double scale =
      1 + b.cwiseAbs().maxCoeff() +
      (rows > 0 ? normals.topRows(rows).cwiseAbs().maxCoeff() : 0.0) * voltage_limit;
  double best = -std::numeric_limits<double>::infinity();
  int idx[4];
  for (idx[0] = 0; idx[0] < total; ++idx[0])
    for (idx[1] = idx[0] + 1; idx[1] < total; ++idx[1])
      for (idx[2] = idx[1] + 1; idx[2] < total; ++idx[2])
        for (idx[3] = idx[2] + 1; idx[3] < total; ++idx[3]) {
          Eigen::Matrix4d S;
          Eigen::Vector4d rhs;
          for (int k = 0; k < 4; ++k) {
            S.row(k) = A.row(idx[k]);
            rhs(k) = b(idx[k]);
          }
          const Eigen::FullPivLU<Eigen::Matrix4d> lu(S);
          if (lu.rank() < 4) continue;
          const Eigen::Vector4d z = lu.solve(rhs);
          if (((A * z - b).array() <= 1e-9 * scale).all()) best = std::max(best, z(3));
        }
  // Without rows s is unbounded above (no vertex bounds it): the margin of no row is +∞.
  return rows == 0 ? std::numeric_limits<double>::infinity() : best;
}

VoltagePolytope voltagePolytope(const ReactionCondition& reaction, const NoSlipCondition* no_slip,
                                const VoltageBox& box, const Vec3& v, double reaction_slack,
                                double friction_slack) {
  VoltagePolytope p;
  p.voltage_limit = box.limit();
  // Theorem 1: C^N U + f^ε(v) ≥ slack.
  p.normals.topRows<3>() = reaction.halfSpaceNormals();
  p.offsets.head<3>() = Vec3::Constant(reaction_slack) - reaction.halfSpaceOffsets(v);
  p.rows = 3;
  if (no_slip) {
    // μN ∓ F is affine in U: value(U) = value(0) + (∂/∂U) U.
    Eigen::Matrix<double, 6, 3> d_dv, d_dU;
    const Eigen::Matrix<double, 6, 1> at_zero =
        no_slip->smoothValueWithGradient(v, Vec3::Zero(), d_dv, d_dU);
    p.normals.bottomRows<6>() = d_dU;
    p.offsets.tail<6>() = Eigen::Matrix<double, 6, 1>::Constant(friction_slack) - at_zero;
    p.rows = 9;
  }
  return p;
}

double bestWorstMarginInVoltageBox(const Eigen::Matrix<double, Eigen::Dynamic, 3>& normals,
                                   const Eigen::VectorXd& offsets, double limit) {
  const int m = static_cast<int>(normals.rows());
  if (m > VoltagePolytope::kMaxRows || offsets.size() != m)
    throw std::invalid_argument("bestWorstMarginInVoltageBox: " + std::to_string(m) +
                                " rows (at most " + std::to_string(VoltagePolytope::kMaxRows) +
                                ", one offset each)");
  VoltagePolytope p;
  p.rows = m;
  p.voltage_limit = limit;
  p.normals.topRows(m) = normals;
  p.offsets.head(m) = -offsets;
  return p.bestWorstMargin();
}

}  // namespace omniplan
