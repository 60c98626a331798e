#pragma once
// Robust no-overturn, voltage and no-slip rows (docs/robust.md §2–§3.1): the motion (pose, v, v̇)
// of the nominal vehicle is fixed; every vehicle p of the uncertainty box that follows it needs
// U(p) and has N(p), F(p). The rows are ≥ 0 when N_i(p) ≥ ε, |U_i(p)| ≤ U_max − U_reserve and
// |F_i(p)| ≤ μ N_i(p) for every p of the box: exact worst cases over the box for N, for U and F
// up to a bound of r² size (docs/robust.md §3, §3.1). Per state: fixed-size, allocation-free, with
// the gradient in (v, v̇).
#include <Eigen/Core>
#include <array>

#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

// One row's value and gradient in (v, v̇) = (v1, v2, v3, v̇1, v̇2, v̇3).
using RobustGradient = Eigen::Matrix<double, 1, 6>;
using RobustHessian = Eigen::Matrix<double, 6, 6>;

constexpr int kMaxRobustReactionRows = 3 * 2 * 2;          // wheels × mass × height corners
constexpr int kMaxRobustVoltageRows = 3 * 2 * 2 * 2 * 2;   // wheels × sign × m × Λ² × c2
constexpr int kMaxRobustFrictionRows = 3 * 2 * 2 * 2 * 2;  // wheels × sign × m × h × Λ²
constexpr int kMaxRobustRows =
    kMaxRobustReactionRows + kMaxRobustVoltageRows + kMaxRobustFrictionRows;

struct RobustRows {
  int count = 0;  // reaction rows first (newtons), then voltage rows (volts), then no-slip (N)
  std::array<double, kMaxRobustRows> value{};
  std::array<RobustGradient, kMaxRobustRows> gradient{};
};

class RobustConditions {
 public:
  // `voltage_limit` is U_max, `voltage_reserve` U_reserve (< U_max), `reaction_margin` ε.
  // `friction` μ > 0 adds the no-slip rows μ N_i(p) ∓ F_i(p) − `friction_floor` ≥ 0 (newtons);
  // 0: none (a map without μ).
  RobustConditions(const Vehicle& nominal, const ParameterUncertainty& uncertainty,
                   double reaction_margin, double voltage_limit, double voltage_reserve,
                   double friction = 0, double friction_floor = 0);

  int reactionRows() const { return 3 * mass_count_ * height_count_; }
  int voltageRows() const { return 6 * mass_count_ * yaw_count_ * damping_count_; }
  int frictionRows() const {
    return friction_ > 0 ? 6 * mass_count_ * height_count_ * yaw_count_ : 0;
  }
  int rows() const { return reactionRows() + voltageRows() + frictionRows(); }
  int firstFrictionRow() const { return reactionRows() + voltageRows(); }
  // Rows in newtons (reaction and no-slip rows), the others in volts.
  bool isForceRow(int r) const { return r < reactionRows() || r >= firstFrictionRow(); }
  // Wheel of row r (0, 1, 2).
  int wheelOfRow(int r) const { return r % 3; }

  // The rows at (v, v̇) of the nominal vehicle; gradients when `with_gradient`.
  void evaluate(const Vec3& v, const Vec3& vdot, RobustRows& out, bool with_gradient = true) const;
  // hessian += Σ_r weights[r] ∇²row_r and gradient += Σ_r weights[r] ∇row_r, in (v, v̇), for
  // the Lagrangian Hessian (weights: one per row, in row order).
  void addWeightedHessian(const Vec3& v, const Vec3& vdot, const double* weights,
                          RobustHessian& hessian, RobustGradient& gradient) const;
  // min over the reaction rows (worst N_i(p) − ε over the box) and over the voltage rows
  // (U_max − U_reserve − worst |U_i(p)|).
  void worstMargins(const Vec3& v, const Vec3& vdot, double& reaction, double& voltage) const;
  // min over the no-slip rows (worst μ N_i(p) − |F_i(p)| − floor over the box); +∞ without μ.
  double worstFrictionMargin(const Vec3& v, const Vec3& vdot) const;

  const Vehicle& nominal() const { return *nominal_; }
  double voltageAllowance() const { return allowance_; }  // U_max − U_reserve

 private:
  template <class T, class Reaction, class Voltage, class Friction>
  void forEachRow(const Vec3& v, const Vec3& vdot, Reaction&& reaction, Voltage&& voltage,
                  Friction&& friction) const;

  const Vehicle* nominal_;
  ParameterUncertainty u_;
  double margin_, allowance_;
  double friction_, friction_floor_;  // μ (0: no no-slip rows), N
  int mass_count_, height_count_, yaw_count_, damping_count_;
  std::array<double, 2> masses_{}, heights_{}, yaw_inertias_{}, dampings_{};  // corner values
  double c1_min_ = 0;
  Mat3 support_inv_;  // A⁻¹ of the nominal geometry
  Mat3 force_map_;    // M = Σ⁻ᵀ diag(1, 1, 1/Λ): R sinγ_i F_i = e_iᵀ M w
  Eigen::RowVector3d spin_cos_, spin_sin_;  // λ² cos βᵀ Σ, λ² sin βᵀ Σ
};

// Worst N_i − ε and worst U_max − U_reserve − |U_i| over a list of vehicles following the nominal
// motion, each evaluated by its own Vehicle (inverse dynamics, then reactions): the independent
// check of the rows (tests, and the open-loop vertex check of a plan). Builds the vehicles once.
class PerturbedVehicleCheck {
 public:
  PerturbedVehicleCheck(const Vehicle& nominal, const std::vector<ParameterDeviation>& deviations);
  // The motion of the nominal vehicle's S (pseudovelocities v, v̇) as pseudovelocities of
  // vehicle k's own centre of mass.
  void motionOf(int k, const Vec3& v, const Vec3& vdot, Vec3& v_k, Vec3& vdot_k) const;
  // Min over the vehicles of min_i N_i and max over them of max_i |U_i|.
  void extremes(const Vec3& v, const Vec3& vdot, double& min_reaction, double& max_voltage) const;
  // Min over the vehicles and wheels of μ N_i − |F_i| (newtons; ≥ 0 where no wheel slips).
  double minFrictionMargin(const Vec3& v, const Vec3& vdot, double friction) const;
  int size() const { return static_cast<int>(vehicles_.size()); }
  const Vehicle& vehicle(int k) const { return vehicles_[k]; }

 private:
  const Vehicle* nominal_;
  std::vector<ParameterDeviation> deviations_;
  std::vector<Vehicle> vehicles_;
};

}  // namespace omniplan
