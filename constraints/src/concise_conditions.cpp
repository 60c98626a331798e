#include "omniplan/constraints/concise_conditions.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "omniplan/dynamics/model.hpp"

namespace omniplan {

double theorem2Radius(const Vehicle& vehicle, const Vec3& v, double margin) {
  const Vec3 f = reactionOffset(vehicle, v) - Vec3::Constant(margin);
  return (f.array() / vehicle.CNRowNorms().array()).minCoeff();
}

namespace {
// On the speed circle f_i = const + g·(v1, v2) with g = (a_i1 ω + b_i1, a_i2 ω + b_i2).
Eigen::Vector2d circleGradient(const Vehicle& vehicle, int wheel, double yaw_rate) {
  const Mat3& a = vehicle.AN();
  const Mat3& b = vehicle.BN();
  return {a(wheel, 0) * yaw_rate + b(wheel, 0), a(wheel, 1) * yaw_rate + b(wheel, 1)};
}
}  // namespace

Vec3 theorem3WheelMinima(const Vehicle& vehicle, double speed, double yaw_rate, double margin) {
  const Mat3& a = vehicle.AN();
  const Mat3& b = vehicle.BN();
  const double lambda = vehicle.lambda(), g = vehicle.params().gravity;
  const double w = yaw_rate;
  Vec3 V;
  for (int i = 0; i < 3; ++i)
    V(i) = -speed * circleGradient(vehicle, i, w).norm() + (a(i, 2) * w + b(i, 2)) * lambda * w +
           vehicle.DN()(i) * g - margin;
  return V;
}

double theorem3Radius(const Vehicle& vehicle, double speed, double yaw_rate, double margin) {
  return (theorem3WheelMinima(vehicle, speed, yaw_rate, margin).array() /
          vehicle.CNRowNorms().array())
      .minCoeff();
}

Vec3 theorem3Minimizer(const Vehicle& vehicle, int wheel, double speed, double yaw_rate) {
  const Eigen::Vector2d g = circleGradient(vehicle, wheel, yaw_rate);
  const double norm = g.norm();
  // g = 0: f_i is constant on the circle; any point is a minimiser.
  const Eigen::Vector2d planar =
      norm > 0 ? Eigen::Vector2d(-speed * g / norm) : Eigen::Vector2d(speed, 0.0);
  return {planar(0), planar(1), vehicle.lambda() * yaw_rate};
}

// ---------------------------------------------------------------------------------------------
// Theorem 4

Theorem4Bound::Theorem4Bound(const Vehicle& vehicle) : vehicle_(&vehicle) {
  // Whitening: K = L Lᵀ, w = Lᵀ v, so ½ vᵀK v = ½‖w‖².
  const Mat3 L_inv =
      vehicle.kineticCholeskyL().triangularView<Eigen::Lower>().solve(Mat3(Mat3::Identity()));
  whiten_back_ = L_inv.transpose();
  const double g = vehicle.params().gravity;
  for (int i = 0; i < 3; ++i) {
    Mat3 G = L_inv * reactionOffsetHessian(vehicle, i) * L_inv.transpose();
    G = 0.5 * (G + G.transpose());
    const Eigen::SelfAdjointEigenSolver<Mat3> eigen(G);
    Wheel& w = wheels_[i];
    w.eigenvectors = eigen.eigenvectors();
    w.eigenvalues = eigen.eigenvalues();
    w.gradient = w.eigenvectors.transpose() * (L_inv * vehicle.BN().row(i).transpose());
    w.offset = vehicle.DN()(i) * g;
  }
}

SphereMinimum minimizeOnSphere(const Vec3& lambda, const Vec3& beta, double rho) {
  SphereMinimum s;
  s.z.setZero();
  s.value = 0;
  s.multiplier = std::numeric_limits<double>::infinity();
  if (!(rho > 0)) return s;

  // Eigenvalues equal to λ_1 up to rounding belong to the lowest eigenspace: their gap is
  // exactly 0, so the hard-case test sees the whole eigenspace (repeated λ_1 included).
  const double scale = lambda.cwiseAbs().maxCoeff();
  Vec3 gap;
  for (int j = 0; j < 3; ++j) {
    const double d = lambda(j) - lambda(0);
    gap(j) = d <= 1e-12 * scale ? 0.0 : d;
  }
  double beta_low2 = 0;  // ‖β‖² on the lowest eigenspace
  for (int j = 0; j < 3; ++j)
    if (gap(j) == 0) beta_low2 += beta(j) * beta(j);
  const double beta_norm = beta.norm();

  // Terms of the secular function taking part (the lowest eigenspace drops out when β is 0
  // there: its components are then set by the norm, not by the multiplier).
  bool active[3] = {true, true, true};
  double lo = 0, hi = 0;  // bracket for t = μ + λ_1 ≥ 0
  const bool low_vanishes = std::sqrt(beta_low2) <= 1e-13 * (beta_norm + rho * scale);
  bool hard = false;
  if (low_vanishes) {
    double rest2 = 0;  // ‖z‖² at μ = −λ_1 from the other eigenspaces
    double rest_beta2 = 0, min_gap = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j) {
      if (gap(j) == 0) {
        active[j] = false;
        continue;
      }
      rest2 += beta(j) * beta(j) / (gap(j) * gap(j));
      rest_beta2 += beta(j) * beta(j);
      min_gap = std::min(min_gap, gap(j));
      lo = std::max(lo, std::abs(beta(j)) / rho - gap(j));
    }
    if (rest2 <= rho * rho) {
      hard = true;  // μ = −λ_1; the lowest eigenvector fills the norm
      for (int j = 0; j < 3; ++j) s.z(j) = active[j] ? -beta(j) / gap(j) : 0.0;
      const double fill = std::sqrt(std::max(0.0, rho * rho - rest2));
      s.z(0) = beta(0) > 0 ? -fill : fill;  // the sign that makes β_1 z_1 ≤ 0
      s.multiplier = -lambda(0);
    } else {
      hi = std::max(lo, std::sqrt(rest_beta2) / rho - min_gap);
    }
  } else {
    lo = std::sqrt(beta_low2) / rho;  // ‖z‖ ≥ ‖β_low‖ / t
    for (int j = 0; j < 3; ++j) lo = std::max(lo, std::abs(beta(j)) / rho - gap(j));
    hi = std::max(lo, beta_norm / rho);  // ‖z‖ ≤ ‖β‖ / t
  }

  if (!hard) {
    // ψ(t) = 1/‖z(t)‖ − 1/ρ is increasing and concave for t > 0, so Newton from the left of the
    // root climbs monotonically to it; the bracket catches rounding at the ends.
    double t = lo;
    for (int iter = 0; iter < 100; ++iter) {
      double n2 = 0, n3 = 0;
      for (int j = 0; j < 3; ++j) {
        if (!active[j]) continue;
        const double d = gap(j) + t;
        const double q = beta(j) * beta(j) / (d * d);
        n2 += q;
        n3 += q / d;
      }
      const double n = std::sqrt(n2);
      if (n > rho)
        lo = t;
      else
        hi = t;
      if (std::abs(n - rho) <= 1e-15 * rho || !(n3 > 0)) break;
      double next = t + (n - rho) * n2 / (rho * n3);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool converged = std::abs(next - t) <= 1e-15 * std::max(t, next);
      t = next;
      if (converged) break;
    }
    for (int j = 0; j < 3; ++j) s.z(j) = active[j] ? -beta(j) / (gap(j) + t) : 0.0;
    s.multiplier = t - lambda(0);
  }

  // Put z exactly on the sphere, so the value is that of a feasible point.
  const double norm = s.z.norm();
  if (norm > 0) s.z *= rho / norm;
  double value = 0;
  for (int j = 0; j < 3; ++j) value += (0.5 * lambda(j) * s.z(j) + beta(j)) * s.z(j);
  s.value = value;
  return s;
}

namespace {
// ρ = √(2H); NaN for an invalid energy, so it is never mistaken for a certificate.
double sphereRadius(double energy) {
  return energy >= 0 ? std::sqrt(2.0 * energy) : std::numeric_limits<double>::quiet_NaN();
}
template <class Wheel>
double wheelValue(const Wheel& w, double rho) {
  return w.offset + minimizeOnSphere(w.eigenvalues, w.gradient, rho).value;
}
}  // namespace

Vec3 Theorem4Bound::wheelMinima(double energy, double margin) const {
  const double rho = sphereRadius(energy);
  Vec3 H;
  for (int i = 0; i < 3; ++i) H(i) = std::isnan(rho) ? rho : wheelValue(wheels_[i], rho) - margin;
  return H;
}

Vec3 Theorem4Bound::wheelMinima(double energy, double margin, Vec3& d_denergy) const {
  const double rho = sphereRadius(energy);
  Vec3 H;
  for (int i = 0; i < 3; ++i) {
    if (std::isnan(rho)) {
      H(i) = d_denergy(i) = rho;
      continue;
    }
    const Wheel& w = wheels_[i];
    const SphereMinimum s = minimizeOnSphere(w.eigenvalues, w.gradient, rho);
    H(i) = w.offset + s.value - margin;
    d_denergy(i) = -s.multiplier;
  }
  return H;
}

double Theorem4Bound::radius(double energy, double margin) const {
  return (wheelMinima(energy, margin).array() / vehicle_->CNRowNorms().array()).minCoeff();
}

Vec3 Theorem4Bound::minimizer(int wheel, double energy) const {
  const Wheel& w = wheels_[wheel];
  const SphereMinimum s = minimizeOnSphere(w.eigenvalues, w.gradient, sphereRadius(energy));
  return whiten_back_ * (w.eigenvectors * s.z);
}

// ---------------------------------------------------------------------------------------------
// Symmetric vehicle (docs/model.md §6)

namespace symmetric {
namespace {
struct Constants {
  double m, h, R, rho, Lambda, spin, c1, c2, g;  // spin = λ², Lambda = Λ
};
Constants constants(const VehicleParams& p) {
  return {p.mass,
          p.com_height,
          p.wheel_radius,
          p.wheels[0].distance,
          std::sqrt(p.yaw_inertia),
          p.wheel_spin_inertia,
          p.motor_c1,
          p.motor_c2,
          p.gravity};
}
}  // namespace

double reactionGain(const VehicleParams& p) {
  const Constants c = constants(p);
  return (2 * c.m * c.h * c.R + 3 * c.spin) / (c.rho * (2 * c.m * c.R * c.R + 3 * c.spin));
}

Vec3 reactions(const VehicleParams& p, const Vec3& v, const Vec3& U) {
  const Constants c = constants(p);
  const double k = reactionGain(p);
  const double gyro = c.spin / (c.Lambda * c.R);  // λ²/(ΛR)
  const double drag = c.c2 / c.R;                 // c2/R
  const double drive = c.c1 / std::sqrt(3.0);     // c1/√3
  const double s3 = std::sqrt(3.0);
  const double rest = c.m * c.g / 3;
  return {k * (gyro * v(2) * (v(0) + s3 * v(1)) / 2 + drag * (s3 * v(0) - v(1)) / 2 +
               drive * (U(1) - U(2))) +
              rest,
          k * (-gyro * v(0) * v(2) + drag * v(1) + drive * (U(2) - U(0))) + rest,
          k * (gyro * v(2) * (v(0) - s3 * v(1)) / 2 + drag * (-s3 * v(0) - v(1)) / 2 +
               drive * (U(0) - U(1))) +
              rest};
}

double controlRowNorm(const VehicleParams& p) {
  return reactionGain(p) * p.motor_c1 * std::sqrt(2.0 / 3.0);
}

double theorem3WheelMinimum(const VehicleParams& p, double speed, double yaw_rate, double margin) {
  const Constants c = constants(p);
  return c.m * c.g / 3 - margin -
         reactionGain(p) / c.R * speed *
             std::sqrt(c.spin * c.spin * yaw_rate * yaw_rate + c.c2 * c.c2);
}

double energySwitch(const VehicleParams& p) {
  const Constants c = constants(p);
  return c.c2 * c.c2 * (c.Lambda * c.Lambda * c.R * c.R + 3 * c.spin * c.rho * c.rho) /
         (2 * c.spin * c.spin * c.R * c.R);
}

double theorem4WheelMinimum(const VehicleParams& p, double energy, double margin) {
  const Constants c = constants(p);
  const double k = reactionGain(p);
  const double a = c.m + 3 * c.spin / (2 * c.R * c.R);                                   // K11
  const double kc = 1 + 3 * c.spin * c.rho * c.rho / (c.Lambda * c.Lambda * c.R * c.R);  // K33
  const double q = k * c.spin / (c.Lambda * c.R);
  const double pp = k * c.c2 / c.R;
  const double rest = c.m * c.g / 3 - margin;
  if (energy <= energySwitch(p)) return rest - pp * std::sqrt(2 * energy / a);
  return rest - q * energy / std::sqrt(a * kc) - pp * pp / (2 * q) * std::sqrt(kc / a);
}
}  // namespace symmetric

}  // namespace omniplan
