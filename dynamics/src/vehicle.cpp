#include "omniplan/dynamics/vehicle.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan {
namespace {

// The accepted range of each parameter [SI units]: wide enough for any real omnivehicle, from a
// toy robot to a warehouse transporter, narrow enough that every derived matrix stays finite and
// well conditioned (docs/formats.md, vehicle file). Zero and negative values keep their own
// messages ("must be positive" / "must not be negative").
struct Range {
  double min, max;
  bool zero_allowed;
};
constexpr Range kMass{1e-3, 1e5, false};           // m [kg]
constexpr Range kLength{1e-4, 100, false};         // h, R [m]
constexpr Range kOffset{0, 100, true};             // δ_i, footprint radius [m]
constexpr double kMaxComOffset = 100;              // |Δ_ξ|, |Δ_η| [m]
constexpr Range kYawInertia{1e-8, 1e6, false};     // Λ² [kg m²]
constexpr Range kSpinInertia{1e-12, 1e4, false};   // λ² [kg m²]
constexpr Range kTorquePerVolt{1e-6, 1e4, false};  // c1 [N m / V]
constexpr Range kBackEmf{0, 1e4, true};            // c2 [N m s]
constexpr Range kGravity{1e-2, 1e3, false};        // g [m/s²]
constexpr double kMaxAngle = 1e4;                  // |angle| [rad]

std::string rangeText(const Range& r) {
  char text[64];
  std::snprintf(text, sizeof text, "[%g, %g]", r.min, r.max);
  return text;
}

void requireIn(double x, const Range& r, const std::string& field) {
  if (!std::isfinite(x)) throw InputError("vehicle." + field, "must be finite");
  if (x < 0 || (x == 0 && !r.zero_allowed))
    throw InputError("vehicle." + field,
                     r.zero_allowed ? "must not be negative" : "must be positive");
  if ((x < r.min && !(x == 0 && r.zero_allowed)) || x > r.max)
    throw InputError("vehicle." + field, "must be in " + rangeText(r) + " (SI units)");
}

void requireSignedOffset(double x, const std::string& field) {
  if (!std::isfinite(x)) throw InputError("vehicle." + field, "must be finite");
  if (std::abs(x) > kMaxComOffset)
    throw InputError("vehicle." + field, "must be in [-100, 100] (SI units)");
}

void requireAngle(double x, const std::string& field) {
  if (!std::isfinite(x)) throw InputError("vehicle." + field, "must be finite");
  if (std::abs(x) > kMaxAngle) throw InputError("vehicle." + field, "must be in [-1e4, 1e4] rad");
}

void validate(const VehicleParams& p) {
  requireIn(p.mass, kMass, "mass");
  requireIn(p.com_height, kLength, "com_height");
  requireSignedOffset(p.com_offset, "com_offset");
  requireSignedOffset(p.com_offset_xi, "com_offset_xi");
  requireIn(p.wheel_radius, kLength, "wheel_radius");
  requireIn(p.yaw_inertia, kYawInertia, "yaw_inertia");
  requireIn(p.wheel_spin_inertia, kSpinInertia, "wheel_spin_inertia");
  requireIn(p.motor_c1, kTorquePerVolt, "motor_c1");
  requireIn(p.motor_c2, kBackEmf, "motor_c2");
  requireIn(p.gravity, kGravity, "gravity");
  requireIn(p.footprint_radius, kOffset, "footprint_radius");
  for (int i = 0; i < 3; ++i) {
    const std::string w = "wheels[" + std::to_string(i) + "].";
    const WheelParams& wp = p.wheels[i];
    requireIn(wp.distance, kOffset, w + "distance");
    requireAngle(wp.position_angle, w + "position_angle");
    requireAngle(wp.axle_angle, w + "axle_angle");
    requireAngle(wp.roller_angle, w + "roller_angle");
    if (std::abs(std::sin(wp.roller_angle)) < 1e-9)
      throw InputError("vehicle." + w + "roller_angle", "sin(gamma) must not be 0");
  }
}

// Within the ranges every derived constant is finite; this is the last guard.
void requireFinite(const Mat3& m, const char* name) {
  if (!m.allFinite())
    throw InputError("vehicle", std::string("the derived matrix ") + name +
                                    " is not finite (parameters too extreme)");
}

}  // namespace

VehicleParams paperSymmetricParams() {
  VehicleParams p;
  p.name = "paper_symmetric";
  p.mass = 3.0;
  p.com_height = 0.20;
  p.com_offset = 0.0;
  p.wheel_radius = 0.05;
  p.yaw_inertia = 5e-2;
  p.wheel_spin_inertia = 5e-4;
  p.motor_c1 = 1e-2;
  p.motor_c2 = 2.5e-4;
  p.gravity = 9.81;
  p.footprint_radius = 0.2;
  const double angles[3] = {-kPi / 6, kPi / 2, 7 * kPi / 6};
  for (int i = 0; i < 3; ++i) p.wheels[i] = {0.15, angles[i], angles[i], kPi / 2};
  return p;
}

namespace {
// The model's parameters: a motor block becomes c1, c2 and the rotor's share of λ².
VehicleParams resolveMotor(const VehicleParams& params) {
  if (!params.motor) return params;
  if (params.motor_c1 != 0 || params.motor_c2 != 0)
    throw InputError("vehicle.motor",
                     "give either the motor block or motor_c1 and motor_c2, not both");
  const MotorConstants k = motorConstants(*params.motor);
  VehicleParams p = params;
  p.motor.reset();
  p.motor_c1 = k.c1;
  p.motor_c2 = k.c2;
  p.wheel_spin_inertia += k.added_spin_inertia;
  // The derived constants must lie in the ranges of the direct form.
  auto derived = [](double x, const Range& r, const char* name, const char* unit) {
    if (x >= r.min && x <= r.max) return;
    char text[160];
    std::snprintf(text, sizeof text, "gives %s = %g %s, outside %s", name, x, unit,
                  rangeText(r).c_str());
    throw InputError("vehicle.motor", text);
  };
  derived(p.motor_c1, kTorquePerVolt, "c1", "N m/V");
  derived(p.motor_c2, kBackEmf, "c2", "N m s");
  derived(p.wheel_spin_inertia, kSpinInertia, "wheel_spin_inertia", "kg m^2");
  return p;
}
}  // namespace

Vehicle::Vehicle(const VehicleParams& params) : params_(resolveMotor(params)), given_(params) {
  validate(params_);
  const VehicleParams& p = params_;
  lambda_ = std::sqrt(p.yaw_inertia);
  const double R = p.wheel_radius;
  const double spin = p.wheel_spin_inertia;  // λ²

  double scale = 0;  // size of the wheel base, for relative singularity tests
  for (int i = 0; i < 3; ++i) {
    const WheelParams& w = p.wheels[i];
    // SM_i = a_i e_ξ + b_i e_η − h e_z with QS = Δ_ξ e_ξ + Δ_η e_η (docs/model.md §10).
    contact_a_(i) = w.distance * std::cos(w.position_angle) - p.com_offset_xi;
    contact_b_(i) = w.distance * std::sin(w.position_angle) - p.com_offset;
    cos_beta_(i) = std::cos(w.axle_angle);
    sin_beta_(i) = std::sin(w.axle_angle);
    const double sg = std::sin(w.roller_angle);
    roller_scale_(i) = 1.0 / (R * sg);
    const double phi = w.axle_angle + w.roller_angle;  // φ_i: roller axis direction
    sigma_(i, 0) = std::cos(phi) * roller_scale_(i);
    sigma_(i, 1) = std::sin(phi) * roller_scale_(i);
    // σ_i3 = (a_i sin φ_i − b_i cos φ_i)/(Λ R sin γ_i); at Δ_ξ = 0 the §2 form, kept so that
    // the nominal numbers stay bit-identical.
    const double yaw_arm =
        p.com_offset_xi == 0
            ? p.com_offset * std::cos(phi) + w.distance * std::sin(phi - w.position_angle)
            : contact_a_(i) * std::sin(phi) - contact_b_(i) * std::cos(phi);
    sigma_(i, 2) = yaw_arm * roller_scale_(i) / lambda_;
    scale = std::max(scale, std::hypot(contact_a_(i), contact_b_(i)));
  }

  support_.row(0).setOnes();
  support_.row(1) = contact_b_.transpose();
  support_.row(2) = -contact_a_.transpose();
  support_det_ = support_.determinant();
  if (!(scale > 0) || std::abs(support_det_) < 1e-9 * scale * scale)
    throw InputError("vehicle.wheels",
                     "contact points are collinear (det A = 0): the reactions are undetermined");

  const Eigen::FullPivLU<Mat3> sigma_lu(sigma_);
  // rcond() is NaN (not 0) for an exactly singular matrix, hence the negated test.
  if (!sigma_lu.isInvertible() || !(sigma_lu.rcond() >= 1e-9))
    throw InputError("vehicle.wheels",
                     "the kinematic matrix Sigma is singular (rollers cannot "
                     "move the platform in every direction)");
  sigma_t_inv_ = sigma_.transpose().inverse();

  sigma_gram_ = sigma_.transpose() * sigma_;
  kinetic_ = Vec3(p.mass, p.mass, 1.0).asDiagonal();
  kinetic_ += spin * sigma_gram_;
  kinetic_inv_ = kinetic_.inverse();
  kinetic_l_ = kinetic_.llt().matrixL();

  Mat3 J;
  J << 0, 1, 0, -1, 0, 0, 0, 0, 0;
  Av_ = p.mass * kinetic_inv_ * J;
  Bv_ = -p.motor_c2 * kinetic_inv_ * sigma_gram_;
  Cv_ = p.motor_c1 * kinetic_inv_ * sigma_.transpose();

  // Right-hand side of A N = r (docs/model.md §4): r = P v̇ + (Q v) v3/Λ + (m g, 0, 0).
  const double hm = p.com_height * p.mass;
  const Eigen::RowVector3d cb_sigma = spin * cos_beta_.transpose() * sigma_;
  const Eigen::RowVector3d sb_sigma = spin * sin_beta_.transpose() * sigma_;
  Mat3 P = Mat3::Zero(), Q = Mat3::Zero();
  P.row(1) = -cb_sigma;
  P(1, 1) -= hm;
  P.row(2) = -sb_sigma;
  P(2, 0) += hm;
  Q.row(1) = sb_sigma;
  Q(1, 0) -= hm;
  Q.row(2) = -cb_sigma;
  Q(2, 1) -= hm;
  const Mat3 support_inv = support_.inverse();
  AN_ = support_inv * (P * Av_ + Q);
  BN_ = support_inv * P * Bv_;
  CN_ = support_inv * P * Cv_;
  DN_ = support_inv * Vec3(p.mass, 0, 0);
  cn_row_norms_ = CN_.rowwise().norm();
  requireFinite(kinetic_inv_, "K^-1");
  requireFinite(sigma_t_inv_, "Sigma^-T");
  requireFinite(AN_, "A^N");
  requireFinite(BN_, "B^N");
  requireFinite(CN_, "C^N");
  requireFinite(Mat3(DN_.asDiagonal()), "D^N");
}

}  // namespace omniplan
