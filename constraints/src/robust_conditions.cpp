#include "omniplan/constraints/robust_conditions.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "omniplan/dynamics/model.hpp"

namespace omniplan {

namespace {

// A scalar with its gradient in (v, v̇): forward-mode chain rule, fixed size.
struct Dual {
  double value = 0;
  RobustGradient d = RobustGradient::Zero();
  static Dual constant(double value) { return {value, RobustGradient::Zero()}; }
  static Dual variable(double value, int index) {
    Dual x = constant(value);
    x.d(index) = 1;
    return x;
  }
};
Dual operator+(const Dual& a, const Dual& b) {
  return {a.value + b.value, a.d + b.d};
}
Dual operator-(const Dual& a, const Dual& b) {
  return {a.value - b.value, a.d - b.d};
}
Dual operator*(double s, const Dual& a) {
  return {s * a.value, s * a.d};
}
Dual operator*(const Dual& a, const Dual& b) {
  return {a.value * b.value, a.value * b.d + b.value * a.d};
}
// √(a² + b² + κ²) ≥ √(a² + b²): smooth where the norm alone is not (κ > 0).
Dual smoothNorm(const Dual& a, const Dual& b, double kappa) {
  const double n = std::sqrt(a.value * a.value + b.value * b.value + kappa * kappa);
  return {n, (a.value * a.d + b.value * b.d) / n};
}

// The same with the Hessian too: second-order forward mode, for the Lagrangian Hessian.
struct Dual2 {
  double value = 0;
  RobustGradient d = RobustGradient::Zero();
  RobustHessian H = RobustHessian::Zero();
  static Dual2 constant(double value) {
    return {value, RobustGradient::Zero(), RobustHessian::Zero()};
  }
  static Dual2 variable(double value, int index) {
    Dual2 x = constant(value);
    x.d(index) = 1;
    return x;
  }
};
Dual2 operator+(const Dual2& a, const Dual2& b) {
  return {a.value + b.value, a.d + b.d, a.H + b.H};
}
Dual2 operator-(const Dual2& a, const Dual2& b) {
  return {a.value - b.value, a.d - b.d, a.H - b.H};
}
Dual2 operator*(double s, const Dual2& a) {
  return {s * a.value, s * a.d, s * a.H};
}
Dual2 operator*(const Dual2& a, const Dual2& b) {
  const RobustHessian cross = a.d.transpose() * b.d;
  return {a.value * b.value, a.value * b.d + b.value * a.d,
          a.value * b.H + b.value * a.H + cross + cross.transpose()};
}
// n = √S, S = a² + b² + κ²: ∇n = (a∇a + b∇b)/n, ∇²n = (∇a∇aᵀ + a∇²a + ∇b∇bᵀ + b∇²b − ∇n∇nᵀ)/n.
Dual2 smoothNorm(const Dual2& a, const Dual2& b, double kappa) {
  const double n = std::sqrt(a.value * a.value + b.value * b.value + kappa * kappa);
  const RobustGradient dn = (a.value * a.d + b.value * b.d) / n;
  const RobustHessian H = (a.d.transpose() * a.d + a.value * a.H + b.d.transpose() * b.d +
                           b.value * b.H - dn.transpose() * dn) /
                          n;
  return {n, dn, H};
}

// {nominal (1 − t), nominal (1 + t)}, or {nominal} when t = 0.
int relativeCorners(double nominal, double t, std::array<double, 2>& out) {
  if (t == 0) {
    out = {nominal, nominal};
    return 1;
  }
  out = {nominal * (1 - t), nominal * (1 + t)};
  return 2;
}
int absoluteCorners(double nominal, double t, std::array<double, 2>& out) {
  if (t == 0) {
    out = {nominal, nominal};
    return 1;
  }
  out = {nominal - t, nominal + t};
  return 2;
}

// Smoothing of the norms, as the excess it may add to a row: 1e-3 N and 1e-3 V.
constexpr double kReactionSmoothing = 1e-3;  // N
constexpr double kVoltageSmoothing = 1e-3;   // V
constexpr double kFrictionSmoothing = 1e-3;  // N, per smoothed term (two per no-slip row)

// Corner values of one uncertain parameter: the first `count` (1 or 2) of `values`.
struct Corners {
  const std::array<double, 2>& values;
  int count;
};

// The corners of the parameter box and the nominal geometry that the rows are built from.
struct RobustBox {
  Corners masses, heights, yaw_inertias, dampings;
  const Mat3& support_inv;  // A⁻¹
  const Mat3& force_map;    // M
  double gravity, com_offset, mass_max;
};

// The motion as T: yaw rate and acceleration, the acceleration of S in the platform frame, the
// wheel rates and accelerations (fixed by the platform's motion whatever the parameters), and
// the wheels' spin terms.
template <class T>
struct RobustMotion {
  T yaw_rate, yaw_accel, accel_xi, accel_eta, yaw_rate_sq;  // θ̇, θ̈, a_ξ, a_η, θ̇²
  T chi_rate[3], chi_accel[3];                              // χ̇, χ̈
  T spin_eta, spin_xi;
};

template <class T>
RobustMotion<T> robustMotion(const Vehicle& veh, const Eigen::RowVector3d& spin_cos,
                             const Eigen::RowVector3d& spin_sin, const Vec3& v_in,
                             const Vec3& vdot_in) {
  const double inv_lambda = 1 / veh.lambda();
  T v[3], vd[3];
  for (int k = 0; k < 3; ++k) {
    v[k] = T::variable(v_in(k), k);
    vd[k] = T::variable(vdot_in(k), 3 + k);
  }
  RobustMotion<T> m;
  m.yaw_rate = inv_lambda * v[2];
  m.yaw_accel = inv_lambda * vd[2];
  m.accel_xi = vd[0] - v[1] * m.yaw_rate;
  m.accel_eta = vd[1] + v[0] * m.yaw_rate;
  for (int i = 0; i < 3; ++i) {
    m.chi_rate[i] = T::constant(0);
    m.chi_accel[i] = T::constant(0);
    for (int k = 0; k < 3; ++k) {
      m.chi_rate[i] = m.chi_rate[i] + veh.sigma()(i, k) * v[k];
      m.chi_accel[i] = m.chi_accel[i] + veh.sigma()(i, k) * vd[k];
    }
  }
  // λ² Σ_i (χ̈_i cos β_i − χ̇_i θ̇ sin β_i) and λ² Σ_i (χ̈_i sin β_i + χ̇_i θ̇ cos β_i).
  T cos_rate = T::constant(0), sin_rate = T::constant(0), cos_accel = T::constant(0),
    sin_accel = T::constant(0);
  for (int k = 0; k < 3; ++k) {
    cos_rate = cos_rate + spin_cos(k) * v[k];
    sin_rate = sin_rate + spin_sin(k) * v[k];
    cos_accel = cos_accel + spin_cos(k) * vd[k];
    sin_accel = sin_accel + spin_sin(k) * vd[k];
  }
  m.spin_eta = cos_accel - m.yaw_rate * sin_rate;
  m.spin_xi = sin_accel + m.yaw_rate * cos_rate;
  m.yaw_rate_sq = m.yaw_rate * m.yaw_rate;
  return m;
}

// Reactions (docs/robust.md §2): N(p) = m' A⁻¹ q(h', d) − A⁻¹ (0, s_2, s_3), affine in m',
// in h' and in the offset d; the disk's worst d gives −r ‖∂N_i/∂d‖.
template <class T, class Reaction>
void forEachReactionRow(const RobustMotion<T>& mo, const RobustBox& box, int& row,
                        Reaction&& reaction) {
  const double g = box.gravity, r = box.com_offset;
  const double kappa_n = r > 0 ? kReactionSmoothing / (r * box.mass_max) : 0;
  for (int mi = 0; mi < box.masses.count; ++mi) {
    const double m = box.masses.values[mi];
    for (int hi = 0; hi < box.heights.count; ++hi) {
      const double h = box.heights.values[hi];
      // q(h', 0) = (g, −h' a_η, h' a_ξ); ∂q/∂d_ξ = (0, −h'θ̈, −h'θ̇² − g),
      // ∂q/∂d_η = (0, h'θ̇² + g, −h'θ̈).
      const T q1 = T::constant(g), q2 = -h * mo.accel_eta, q3 = h * mo.accel_xi;
      const T dxi2 = -h * mo.yaw_accel, dxi3 = T::constant(-g) - h * mo.yaw_rate_sq;
      const T deta2 = T::constant(g) + h * mo.yaw_rate_sq, deta3 = -h * mo.yaw_accel;
      for (int i = 0; i < 3; ++i, ++row) {
        const double w1 = box.support_inv(i, 0), w2 = box.support_inv(i, 1),
                     w3 = box.support_inv(i, 2);
        T n = m * (w1 * q1 + w2 * q2 + w3 * q3) - (w2 * mo.spin_eta + w3 * mo.spin_xi);
        if (r > 0) {
          const T grad_xi = w2 * dxi2 + w3 * dxi3, grad_eta = w2 * deta2 + w3 * deta3;
          n = n - (m * r) * smoothNorm(grad_xi, grad_eta, kappa_n);
        }
        reaction(row, n);
      }
    }
  }
}

// Per wheel: α_i, θ̈ M_i3, the disk's bound and g_i (the voltage rows' terms that do not depend
// on the corner).
template <class T>
struct WheelTerms {
  T alpha[3], yaw_term[3], disk[3], g_xi[3], g_eta[3];
};

template <class T>
WheelTerms<T> wheelTerms(const RobustMotion<T>& mo, const RobustBox& box, double c1_min) {
  const double r = box.com_offset;
  const double kappa_u = r > 0 ? kVoltageSmoothing * c1_min / (r * box.mass_max) : 0;
  const double kappa_c = r > 0 ? kVoltageSmoothing * c1_min / (r * r * box.mass_max) : 0;
  WheelTerms<T> w;
  for (int i = 0; i < 3; ++i) {
    const double M1 = box.force_map(i, 0), M2 = box.force_map(i, 1), M3 = box.force_map(i, 2);
    w.alpha[i] = M1 * mo.accel_xi + M2 * mo.accel_eta;
    w.yaw_term[i] = M3 * mo.yaw_accel;  // θ̈ M_i3
    w.disk[i] = T::constant(0);         // max over the disk of ±(g_iᵀd + c_i|d|²), a bound
    if (r > 0) {
      // g_i = e_iᵀ M W, W = [[−θ̇², −θ̈], [θ̈, −θ̇²], [a_η, −a_ξ]].
      w.g_xi[i] = M2 * mo.yaw_accel + M3 * mo.accel_eta - M1 * mo.yaw_rate_sq;
      w.g_eta[i] = -M1 * mo.yaw_accel - M2 * mo.yaw_rate_sq - M3 * mo.accel_xi;
      w.disk[i] = r * smoothNorm(w.g_xi[i], w.g_eta[i], kappa_u) +
                  (r * r) * smoothNorm(w.yaw_term[i], T::constant(0), kappa_c);
    }
  }
  return w;
}

// Voltages (docs/robust.md §3): c1' U_i(p) = m' e_iᵀM[(a_ξ, a_η, 0) + W d + (0, 0, θ̈|d|²)]
// + Λ'² θ̈ M_i3 + c2' χ̇_i + λ² χ̈_i; the worst c1' is the smallest. Wheel innermost, as for
// the reaction rows: row r belongs to wheel r % 3.
template <class T, class Voltage>
void forEachVoltageRow(const RobustMotion<T>& mo, const WheelTerms<T>& w, const RobustBox& box,
                       double spin, int& row, Voltage&& voltage) {
  for (int sign = 1; sign >= -1; sign -= 2)
    for (int mi = 0; mi < box.masses.count; ++mi)
      for (int yi = 0; yi < box.yaw_inertias.count; ++yi)
        for (int ci = 0; ci < box.dampings.count; ++ci)
          for (int i = 0; i < 3; ++i, ++row) {
            const T numerator = box.masses.values[mi] * (sign * w.alpha[i] + w.disk[i]) +
                                (sign * box.yaw_inertias.values[yi]) * w.yaw_term[i] +
                                (sign * box.dampings.values[ci]) * mo.chi_rate[i] +
                                (sign * spin) * mo.chi_accel[i];
            voltage(row, numerator);
          }
}

// No-slip (docs/robust.md §3.1): R sinγ_i F_i(p) = m'(α_i + g_iᵀd + c_i|d|²) + Λ'² c_i (the
// voltage terms without the motor), so with s = ±1/(R sinγ_i)
//   μN_i(p) + s R sinγ_i F_i(p) = m'[μ n_i(h') + s α_i + (μ G_i(h') + s g_i)ᵀd + s c_i|d|²]
//                                 − μ σ_i + s Λ'² c_i,
// whose minimum over the disk is ≥ m'[μ n_i + s α_i − r‖μG_i + s g_i‖ − r²|s c_i|] − μσ_i +
// sΛ'²c_i (exact when s c_i ≤ 0); concave in h', linear in m', affine in Λ'²: corners.
template <class T, class Friction>
void forEachFrictionRow(const RobustMotion<T>& mo, const WheelTerms<T>& w, const RobustBox& box,
                        const Vec3& roller_scale, double mu, int& row, Friction&& friction) {
  const double g = box.gravity, r = box.com_offset;
  const double kappa_f = r > 0 ? kFrictionSmoothing / (r * box.mass_max) : 0;
  for (int sign = -1; sign <= 1; sign += 2)
    for (int mi = 0; mi < box.masses.count; ++mi)
      for (int hi = 0; hi < box.heights.count; ++hi)
        for (int yi = 0; yi < box.yaw_inertias.count; ++yi)
          for (int i = 0; i < 3; ++i, ++row) {
            const double m = box.masses.values[mi], h = box.heights.values[hi];
            const double s = sign * roller_scale(i);
            const double w1 = box.support_inv(i, 0), w2 = box.support_inv(i, 1),
                         w3 = box.support_inv(i, 2);
            // n_i(h') = e_iᵀA⁻¹q(h', 0), σ_i = e_iᵀA⁻¹(0, s_2, s_3) as for the reaction rows.
            const T load = w1 * T::constant(g) + w2 * (-h * mo.accel_eta) + w3 * (h * mo.accel_xi);
            const T spin_load = w2 * mo.spin_eta + w3 * mo.spin_xi;
            T value = m * (mu * load + s * w.alpha[i]) - mu * spin_load +
                      (s * box.yaw_inertias.values[yi]) * w.yaw_term[i];
            if (r > 0) {
              const T grad_xi =
                  w2 * (-h * mo.yaw_accel) + w3 * (T::constant(-g) - h * mo.yaw_rate_sq);
              const T grad_eta =
                  w2 * (T::constant(g) + h * mo.yaw_rate_sq) + w3 * (-h * mo.yaw_accel);
              const double kappa_c = kFrictionSmoothing / (r * r * box.mass_max * std::abs(s));
              value =
                  value -
                  (m * r) * smoothNorm(mu * grad_xi + s * w.g_xi[i], mu * grad_eta + s * w.g_eta[i],
                                       kappa_f) -
                  (m * r * r * std::abs(s)) * smoothNorm(w.yaw_term[i], T::constant(0), kappa_c);
            }
            friction(row, value);
          }
}

}  // namespace

RobustConditions::RobustConditions(const Vehicle& nominal, const ParameterUncertainty& uncertainty,
                                   double reaction_margin, double voltage_limit,
                                   double voltage_reserve, double friction, double friction_floor)
    : nominal_(&nominal),
      u_(uncertainty),
      margin_(reaction_margin),
      allowance_(voltage_limit - voltage_reserve),
      friction_(friction),
      friction_floor_(friction_floor) {
  const VehicleParams& p = nominal.params();
  mass_count_ = relativeCorners(p.mass, u_.mass, masses_);
  height_count_ = absoluteCorners(p.com_height, u_.com_height, heights_);
  yaw_count_ = relativeCorners(p.yaw_inertia, u_.yaw_inertia, yaw_inertias_);
  damping_count_ = relativeCorners(p.motor_c2, u_.motor_c2, dampings_);
  c1_min_ = p.motor_c1 * (1 - u_.motor_c1);
  support_inv_ = nominal.supportMatrix().inverse();
  force_map_ = nominal.sigmaTransposeInverse() * Vec3(1, 1, 1 / nominal.lambda()).asDiagonal();
  spin_cos_ = p.wheel_spin_inertia * nominal.axleCos().transpose() * nominal.sigma();
  spin_sin_ = p.wheel_spin_inertia * nominal.axleSin().transpose() * nominal.sigma();
}

// Every row as a scalar T (Dual: gradient; Dual2: Hessian too), handed over as
// reaction(row, N_i(p) of the row's corner), voltage(row, c1' U_i(p) of its corner, signed) and
// friction(row, μ N_i(p) ± F_i(p) of its corner).
template <class T, class Reaction, class Voltage, class Friction>
void RobustConditions::forEachRow(const Vec3& v_in, const Vec3& vdot_in, Reaction&& reaction,
                                  Voltage&& voltage, Friction&& friction) const {
  const Vehicle& veh = *nominal_;
  const RobustBox box{{masses_, mass_count_},
                      {heights_, height_count_},
                      {yaw_inertias_, yaw_count_},
                      {dampings_, damping_count_},
                      support_inv_,
                      force_map_,
                      veh.params().gravity,
                      u_.com_offset,
                      masses_[mass_count_ - 1]};
  const RobustMotion<T> motion = robustMotion<T>(veh, spin_cos_, spin_sin_, v_in, vdot_in);
  int row = 0;
  forEachReactionRow(motion, box, row, reaction);
  const WheelTerms<T> wheels = wheelTerms(motion, box, c1_min_);
  forEachVoltageRow(motion, wheels, box, veh.params().wheel_spin_inertia, row, voltage);
  if (friction_ <= 0) return;
  forEachFrictionRow(motion, wheels, box, veh.rollerScale(), friction_, row, friction);
}

void RobustConditions::evaluate(const Vec3& v, const Vec3& vdot, RobustRows& out,
                                bool with_gradient) const {
  (void)with_gradient;  // the gradient costs little next to the rows; always computed
  forEachRow<Dual>(
      v, vdot,
      [&](int row, const Dual& n) {
        out.value[row] = n.value - margin_;
        out.gradient[row] = n.d;
      },
      [&](int row, const Dual& numerator) {
        out.value[row] = allowance_ - numerator.value / c1_min_;
        out.gradient[row] = -numerator.d / c1_min_;
      },
      [&](int row, const Dual& margin) {
        out.value[row] = margin.value - friction_floor_;
        out.gradient[row] = margin.d;
      });
  out.count = rows();
}

void RobustConditions::addWeightedHessian(const Vec3& v, const Vec3& vdot, const double* weights,
                                          RobustHessian& hessian, RobustGradient& gradient) const {
  forEachRow<Dual2>(
      v, vdot,
      [&](int row, const Dual2& n) {
        hessian += weights[row] * n.H;
        gradient += weights[row] * n.d;
      },
      [&](int row, const Dual2& numerator) {
        const double w = -weights[row] / c1_min_;
        hessian += w * numerator.H;
        gradient += w * numerator.d;
      },
      [&](int row, const Dual2& margin) {
        hessian += weights[row] * margin.H;
        gradient += weights[row] * margin.d;
      });
}

void RobustConditions::worstMargins(const Vec3& v, const Vec3& vdot, double& reaction,
                                    double& voltage) const {
  RobustRows rows;
  evaluate(v, vdot, rows, false);
  const int n = reactionRows();
  reaction = *std::min_element(rows.value.begin(), rows.value.begin() + n);
  voltage = *std::min_element(rows.value.begin() + n, rows.value.begin() + firstFrictionRow());
}

double RobustConditions::worstFrictionMargin(const Vec3& v, const Vec3& vdot) const {
  if (frictionRows() == 0) return std::numeric_limits<double>::infinity();
  RobustRows rows;
  evaluate(v, vdot, rows, false);
  return *std::min_element(rows.value.begin() + firstFrictionRow(),
                           rows.value.begin() + rows.count);
}

PerturbedVehicleCheck::PerturbedVehicleCheck(const Vehicle& nominal,
                                             const std::vector<ParameterDeviation>& deviations)
    : nominal_(&nominal), deviations_(deviations) {
  vehicles_.reserve(deviations.size());
  for (const ParameterDeviation& d : deviations)
    vehicles_.emplace_back(perturbedParams(nominal.params(), d));
}

void PerturbedVehicleCheck::motionOf(int k, const Vec3& v, const Vec3& vdot, Vec3& v_k,
                                     Vec3& vdot_k) const {
  // S_k = S + d in the platform frame: v_S_k = v_S + θ̇ e_z × d, and d is fixed in that frame.
  const ParameterDeviation& d = deviations_[k];
  const double yaw_rate = v(2) / nominal_->lambda(), yaw_accel = vdot(2) / nominal_->lambda();
  const double lambda_k = vehicles_[k].lambda();
  v_k = Vec3(v(0) - yaw_rate * d.com_offset_eta, v(1) + yaw_rate * d.com_offset_xi,
             lambda_k * yaw_rate);
  vdot_k = Vec3(vdot(0) - yaw_accel * d.com_offset_eta, vdot(1) + yaw_accel * d.com_offset_xi,
                lambda_k * yaw_accel);
}

void PerturbedVehicleCheck::extremes(const Vec3& v, const Vec3& vdot, double& min_reaction,
                                     double& max_voltage) const {
  min_reaction = std::numeric_limits<double>::infinity();
  max_voltage = 0;
  for (int k = 0; k < size(); ++k) {
    Vec3 v_k, vdot_k;
    motionOf(k, v, vdot, v_k, vdot_k);
    const Vec3 U = inverseDynamics(vehicles_[k], v_k, vdot_k);
    min_reaction = std::min(min_reaction, reactions(vehicles_[k], v_k, U).minCoeff());
    max_voltage = std::max(max_voltage, U.cwiseAbs().maxCoeff());
  }
}

double PerturbedVehicleCheck::minFrictionMargin(const Vec3& v, const Vec3& vdot,
                                                double friction) const {
  double worst = std::numeric_limits<double>::infinity();
  for (int k = 0; k < size(); ++k) {
    Vec3 v_k, vdot_k;
    motionOf(k, v, vdot, v_k, vdot_k);
    const Vec3 U = inverseDynamics(vehicles_[k], v_k, vdot_k);
    const Vec3 margin =
        friction * reactions(vehicles_[k], v_k, U) - traction(vehicles_[k], v_k, U).cwiseAbs();
    worst = std::min(worst, margin.minCoeff());
  }
  return worst;
}

}  // namespace omniplan
