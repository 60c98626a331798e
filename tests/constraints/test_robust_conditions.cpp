// The robust rows (docs/robust.md §2–§3) against an independent evaluation: each vehicle of the
// box built as its own Vehicle, following the nominal motion (inverse dynamics, then reactions).
// Sampling the box never finds a worse case than the rows claim, and the reaction rows' worst
// case is attained (exact), the voltage and no-slip rows' up to their documented r² excess
// (docs/robust.md §3, §3.1); gradients and Hessians against finite differences.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "omniplan/constraints/no_slip_condition.hpp"
#include "omniplan/constraints/robust_conditions.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "test_support/finite_difference.hpp"
#include "test_support/random_vehicle.hpp"
#include "test_support/uncertainty_box.hpp"

using namespace omniplan;

namespace {

constexpr double kLimit = 24, kReserve = 2.4, kMargin = 1.0;
constexpr double kFriction = 0.8, kFrictionFloor = 0.01;  // μ, N

// Per wheel: the smallest reaction row, the smallest voltage row (the allowance minus the
// largest |U_i| claimed) and the smallest no-slip row (μN_i − |F_i| − floor claimed; 1e300
// without μ).
void rowMinima(const RobustConditions& robust, const Vec3& v, const Vec3& vd, Vec3& reaction,
               Vec3& voltage, Vec3& friction) {
  RobustRows rows;
  robust.evaluate(v, vd, rows);
  reaction.setConstant(1e300);
  voltage.setConstant(1e300);
  friction.setConstant(1e300);
  for (int r = 0; r < rows.count; ++r) {
    Vec3& target = r < robust.reactionRows()       ? reaction
                   : r < robust.firstFrictionRow() ? voltage
                                                   : friction;
    target(robust.wheelOfRow(r)) = std::min(target(robust.wheelOfRow(r)), rows.value[r]);
  }
}

}  // namespace

TEST_CASE("robust rows without uncertainty are the nominal rows", "[constraints][robust]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng);
    const RobustConditions robust(vehicle, ParameterUncertainty{}, kMargin, kLimit, kReserve);
    REQUIRE(robust.rows() == 9);  // 3 reaction rows, 6 voltage rows
    const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
    RobustRows rows;
    robust.evaluate(v, vdot(vehicle, v, U), rows);
    const Vec3 N = reactions(vehicle, v, U);
    for (int i = 0; i < 3; ++i) {
      REQUIRE(rows.value[i] == Approx(N(i) - kMargin).margin(1e-9));
      REQUIRE(rows.value[3 + i] == Approx(kLimit - kReserve - U(i)).margin(1e-9));
      REQUIRE(rows.value[6 + i] == Approx(kLimit - kReserve + U(i)).margin(1e-9));
    }
    // With μ: the nominal no-slip rows μN − F, μN + F (NoSlipCondition), less the floor.
    const RobustConditions with_friction(vehicle, ParameterUncertainty{}, kMargin, kLimit, kReserve,
                                         kFriction, kFrictionFloor);
    REQUIRE(with_friction.rows() == 15);
    REQUIRE(with_friction.frictionRows() == 6);
    with_friction.evaluate(v, vdot(vehicle, v, U), rows);
    const Eigen::Matrix<double, 6, 1> no_slip =
        NoSlipCondition(vehicle, kFriction).smoothValue(v, U);
    for (int r = 0; r < 6; ++r)
      REQUIRE(rows.value[9 + r] == Approx(no_slip(r) - kFrictionFloor).margin(1e-9));
  }
}

TEST_CASE("robust rows bound every sampled vehicle of the box, the reaction bound is attained",
          "[constraints][robust]") {
  std::mt19937 rng(14);
  std::mt19937_64 sampler(15);
  const ParameterUncertainty u = test::everyToleranceBox();
  double tightest_reaction_gap = 1e300, largest_voltage_gap = 0, largest_friction_gap = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(trial));
    const RobustConditions robust(vehicle, u, kMargin, kLimit, kReserve, kFriction, kFrictionFloor);
    std::vector<ParameterDeviation> samples;
    for (int s = 0; s < 400; ++s) samples.push_back(sampleDeviation(u, sampler));
    const PerturbedVehicleCheck random_vehicles(vehicle, samples);
    const PerturbedVehicleCheck rim(vehicle, boxCornersOnRim(u, 720));
    for (int state = 0; state < 5; ++state) {
      const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
      const Vec3 vd = vdot(vehicle, v, U);
      Vec3 reaction_row, voltage_row, friction_row;
      rowMinima(robust, v, vd, reaction_row, voltage_row, friction_row);
      const double claimed_reaction = reaction_row.minCoeff() + kMargin;          // min N_i(p)
      const double claimed_voltage = kLimit - kReserve - voltage_row.minCoeff();  // max |U_i(p)|
      const double claimed_friction = friction_row.minCoeff() + kFrictionFloor;   // min μN − |F|
      for (const PerturbedVehicleCheck* check : {&random_vehicles, &rim}) {
        double min_reaction = 0, max_voltage = 0;
        check->extremes(v, vd, min_reaction, max_voltage);
        INFO("trial " << trial << " state " << state);
        // The samples never beat the claim (the claimed worst case is a bound).
        REQUIRE(min_reaction >= claimed_reaction - 1e-9);
        REQUIRE(max_voltage <= claimed_voltage + 1e-9);
        const double min_friction = check->minFrictionMargin(v, vd, kFriction);
        REQUIRE(min_friction >= claimed_friction - 1e-9);
        if (check == &rim) {
          // Exact for N: the rim's corners reach the claim (up to the 720-angle grid and the
          // 1e-3 N smoothing); for U a bound of r² size.
          tightest_reaction_gap = std::min(tightest_reaction_gap, min_reaction - claimed_reaction);
          REQUIRE(min_reaction - claimed_reaction < 2e-3);
          // The voltage bound's excess (docs/robust.md §3): 2 m' r² |θ̈ M_i3| / c1', M =
          // Σ⁻ᵀ diag(1, 1, 1/Λ), plus the smoothing.
          const VehicleParams& p = vehicle.params();
          const Vec3 M3 = vehicle.sigmaTransposeInverse().col(2) / vehicle.lambda();
          const double excess = 2 * p.mass * (1 + u.mass) * u.com_offset * u.com_offset *
                                    std::abs(vd(2) / vehicle.lambda()) * M3.cwiseAbs().maxCoeff() /
                                    (p.motor_c1 * (1 - u.motor_c1)) +
                                2e-3;
          largest_voltage_gap = std::max(largest_voltage_gap, claimed_voltage - max_voltage);
          REQUIRE(claimed_voltage - max_voltage <= excess);
          // The no-slip bound's excess (docs/robust.md §3.1): 2 m' r² |θ̈ M_i3| / |R sin γ_i| at
          // most, plus the two smoothings (1e-3 N each) and the rim grid.
          double friction_excess = 0;
          for (int i = 0; i < 3; ++i)
            friction_excess =
                std::max(friction_excess, 2 * p.mass * (1 + u.mass) * u.com_offset * u.com_offset *
                                              std::abs(vd(2) / vehicle.lambda()) * std::abs(M3(i)) *
                                              vehicle.rollerScale().cwiseAbs()(i));
          largest_friction_gap = std::max(largest_friction_gap, min_friction - claimed_friction);
          REQUIRE(min_friction - claimed_friction <= friction_excess + 3e-3);
        }
      }
    }
  }
  INFO("reaction gap " << tightest_reaction_gap << " N, voltage gap " << largest_voltage_gap
                       << " V, friction gap " << largest_friction_gap << " N");
  CHECK(tightest_reaction_gap >= 0);
}

TEST_CASE("robust rows per parameter: only the corners' worst case, exact without the offset",
          "[constraints][robust]") {
  // Without com_offset the rows are exact for every parameter: the box's vertices attain them.
  std::mt19937 rng(21);
  ParameterUncertainty u = test::everyToleranceBox();
  u.com_offset = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(trial));
    const RobustConditions robust(vehicle, u, kMargin, kLimit, kReserve, kFriction, kFrictionFloor);
    const PerturbedVehicleCheck vertices(vehicle, boxVertices(u));
    const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
    const Vec3 vd = vdot(vehicle, v, U);
    Vec3 reaction_row, voltage_row, friction_row;
    rowMinima(robust, v, vd, reaction_row, voltage_row, friction_row);
    double min_reaction = 0, max_voltage = 0;
    vertices.extremes(v, vd, min_reaction, max_voltage);
    REQUIRE(min_reaction == Approx(reaction_row.minCoeff() + kMargin).epsilon(1e-10));
    REQUIRE(max_voltage == Approx(kLimit - kReserve - voltage_row.minCoeff()).epsilon(1e-10));
    REQUIRE(vertices.minFrictionMargin(v, vd, kFriction) ==
            Approx(friction_row.minCoeff() + kFrictionFloor).epsilon(1e-10).margin(1e-9));
    REQUIRE(robust.worstFrictionMargin(v, vd) == friction_row.minCoeff());
  }
}

TEST_CASE("robust rows: gradients against finite differences", "[constraints][robust]") {
  std::mt19937 rng(33);
  const ParameterUncertainty u = test::everyToleranceBox();
  for (int trial = 0; trial < 10; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(trial));
    const RobustConditions robust(vehicle, u, kMargin, kLimit, kReserve, kFriction, kFrictionFloor);
    const Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
    Eigen::Matrix<double, 6, 1> x;
    x << v, vdot(vehicle, v, U);
    RobustRows rows;
    robust.evaluate(x.head<3>(), x.tail<3>(), rows);
    REQUIRE(rows.count == robust.rows());
    REQUIRE(rows.count == kMaxRobustRows);
    for (int r = 0; r < rows.count; ++r) {
      auto row = [&](const Eigen::Matrix<double, 6, 1>& y) {
        RobustRows at;
        robust.evaluate(y.head<3>(), y.tail<3>(), at);
        return Eigen::Matrix<double, 1, 1>(at.value[r]);
      };
      const Eigen::Matrix<double, 1, 6> fd = test::centralJacobian<1, 6>(row, x);
      INFO("trial " << trial << " row " << r << ": " << rows.gradient[r] << " vs " << fd);
      REQUIRE((rows.gradient[r] - fd).norm() <= 1e-6 * std::max(1.0, fd.norm()));
    }
  }
}

TEST_CASE("robust rows: weighted Hessian against finite differences of the gradients",
          "[constraints][robust]") {
  std::mt19937 rng(34);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const ParameterUncertainty u = test::everyToleranceBox();
  for (int trial = 0; trial < 12; ++trial) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(trial));
    const RobustConditions robust(vehicle, u, kMargin, kLimit, kReserve, kFriction, kFrictionFloor);
    Vec3 v = test::randomVelocity(rng, vehicle), U = test::randomVoltage(rng);
    if (trial % 4 == 3) {  // near rest, where the smoothed norms bend most
      v *= 1e-3;
      U *= 1e-3;
    }
    Eigen::Matrix<double, 6, 1> x;
    x << v, vdot(vehicle, v, U);
    std::array<double, kMaxRobustRows> weights{};
    for (int r = 0; r < robust.rows(); ++r) weights[r] = unit(rng);
    auto weightedGradient = [&](const Eigen::Matrix<double, 6, 1>& y) {
      RobustRows at;
      robust.evaluate(y.head<3>(), y.tail<3>(), at);
      Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero();
      for (int r = 0; r < at.count; ++r) sum += weights[r] * at.gradient[r].transpose();
      return sum;
    };
    RobustHessian hessian = RobustHessian::Zero();
    RobustGradient gradient = RobustGradient::Zero();
    robust.addWeightedHessian(x.head<3>(), x.tail<3>(), weights.data(), hessian, gradient);
    const RobustHessian fd = test::centralJacobian<6, 6>(weightedGradient, x);
    INFO("trial " << trial << ":\n" << hessian << "\nvs\n" << fd);
    REQUIRE((gradient.transpose() - weightedGradient(x)).norm() <=
            1e-12 * std::max(1.0, gradient.norm()));
    REQUIRE((hessian - hessian.transpose()).norm() <= 1e-12 * std::max(1.0, hessian.norm()));
    REQUIRE((hessian - fd).norm() <= 1e-5 * std::max(1.0, fd.norm()));
  }
}
