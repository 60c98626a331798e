// Time-varying LQR (tracking_lqr.hpp) and the closed-loop law (closed_loop.hpp): the
// linearisation against finite differences, the discretisation against an RK4 integration of
// the linear system, the Riccati gains against a batch least-squares solution and the scalar
// stationary Riccati equation, the measured body point against rigid-body kinematics, and the
// closed loop of the exact vehicle tracking a motion to ≤ 1 mm.
#include <Eigen/Cholesky>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/closed_loop.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/tracking_lqr.hpp"
#include "test_support/finite_difference.hpp"
#include "test_support/random_vehicle.hpp"

using namespace omniplan;
using test::centralJacobian;
using test::relativeError;

namespace {

Vec6 planarRate(const Vehicle& vehicle, const Vec6& x, const Vec3& U) {
  SimState s = SimState::Zero();
  s.head<6>() = x;
  return stateDerivative(vehicle, s, U).head<6>();
}

Vec6 randomPlanarState(std::mt19937& rng, const Vehicle& vehicle) {
  Vec6 x;
  x << test::uniform(rng, -3, 3), test::uniform(rng, -3, 3), test::uniform(rng, -4, 4),
      test::randomVelocity(rng, vehicle);
  return x;
}

}  // namespace

TEST_CASE("planarLinearisation matches finite differences of the state derivative",
          "[dynamics][lqr][jacobian]") {
  std::mt19937 rng(14031);
  for (int k = 0; k < 12; ++k) {
    const Vehicle vehicle = test::randomVehicle(rng, test::cycleOptions(k));
    const Vec6 x = randomPlanarState(rng, vehicle);
    const Vec3 U = test::randomVoltage(rng);
    Mat6 A;
    Mat63 B;
    planarLinearisation(vehicle, x, A, B);
    const Mat6 fd_A =
        centralJacobian<6, 6>([&](const Vec6& y) { return planarRate(vehicle, y, U); }, x);
    const Mat63 fd_B =
        centralJacobian<6, 3>([&](const Vec3& u) { return planarRate(vehicle, x, u); }, U);
    INFO("vehicle " << k);
    CHECK(relativeError(A, fd_A) < 1e-7);
    CHECK(relativeError(B, fd_B) < 1e-7);
  }
}

TEST_CASE("discretise matches an RK4 integration of the linear system with u held",
          "[dynamics][lqr]") {
  std::mt19937 rng(14032);
  const Vehicle vehicle = test::randomVehicle(rng);
  Mat6 A;
  Mat63 B;
  planarLinearisation(vehicle, randomPlanarState(rng, vehicle), A, B);
  const double h = 0.07;
  Mat6 Phi;
  Mat63 Gamma;
  discretise(A, B, h, Phi, Gamma);
  // Columns of [Φ Γ]: the linear ODE from each unit x0 (u = 0) and each unit u (x0 = 0).
  auto integrate = [&](Vec6 x, const Vec3& u) {
    const int steps = 2000;
    const double dt = h / steps;
    auto f = [&](const Vec6& y) -> Vec6 { return A * y + B * u; };
    for (int i = 0; i < steps; ++i) {
      const Vec6 k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2),
                 k4 = f(x + dt * k3);
      x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return x;
  };
  for (int j = 0; j < 6; ++j)
    CHECK((integrate(Vec6::Unit(j), Vec3::Zero()) - Phi.col(j)).cwiseAbs().maxCoeff() < 1e-10);
  for (int j = 0; j < 3; ++j)
    CHECK((integrate(Vec6::Zero(), Vec3::Unit(j)) - Gamma.col(j)).cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE("riccatiGains equal the batch least-squares optimum of a time-varying system",
          "[dynamics][lqr]") {
  // The finite-horizon problem written out as one quadratic in (u_0, …, u_{n−1}): x = S x0 + T u,
  // cost xᵀ Q̄ x + uᵀ R̄ u, minimiser u = −(Tᵀ Q̄ T + R̄)⁻¹ Tᵀ Q̄ S x0. Its rows for u_k as a map of
  // x_k (start the problem at k) must be −K_k.
  std::mt19937 rng(14033);
  std::normal_distribution<double> normal;
  constexpr int n = 5;
  std::vector<Mat6> Phi(n);
  std::vector<Mat63> Gamma(n);
  for (int k = 0; k < n; ++k) {
    Phi[k] = Mat6::Identity() + 0.3 * Mat6::NullaryExpr([&] { return normal(rng); });
    Gamma[k] = Mat63::NullaryExpr([&] { return normal(rng); });
  }
  Vec6 q_diag, qf_diag;
  q_diag << 1, 2, 3, 0.5, 0.7, 1.1;
  qf_diag << 10, 9, 8, 7, 6, 5;
  const Mat6 Q = q_diag.asDiagonal(), Q_final = qf_diag.asDiagonal();
  Mat3 R;
  R << 2, 0.3, 0, 0.3, 1, 0.1, 0, 0.1, 0.5;
  const std::vector<FeedbackGain> K = riccatiGains(Phi, Gamma, Q, R, Q_final);
  REQUIRE(K.size() == n);

  for (int start = 0; start < n; ++start) {
    const int m = n - start;  // steps from `start`
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(6 * m, 6), T = Eigen::MatrixXd::Zero(6 * m, 3 * m);
    Eigen::MatrixXd Qbar = Eigen::MatrixXd::Zero(6 * m, 6 * m),
                    Rbar = Eigen::MatrixXd::Zero(3 * m, 3 * m);
    // Row block i is x_{start+i+1}.
    Eigen::MatrixXd prev_S = Eigen::MatrixXd::Identity(6, 6),
                    prev_T = Eigen::MatrixXd::Zero(6, 3 * m);
    for (int i = 0; i < m; ++i) {
      const int k = start + i;
      const Eigen::MatrixXd next_S = Phi[k] * prev_S;
      Eigen::MatrixXd next_T = Phi[k] * prev_T;
      next_T.block(0, 3 * i, 6, 3) += Gamma[k];
      S.block(6 * i, 0, 6, 6) = next_S;
      T.block(6 * i, 0, 6, 3 * m) = next_T;
      Qbar.block(6 * i, 6 * i, 6, 6) = i + 1 == m ? Q_final : Q;
      Rbar.block(3 * i, 3 * i, 3, 3) = R;
      prev_S = next_S;
      prev_T = next_T;
    }
    // The x_start term xᵀ Q x does not depend on u.
    const Eigen::MatrixXd H = T.transpose() * Qbar * T + Rbar;
    const Eigen::MatrixXd first = (-H.ldlt().solve(T.transpose() * Qbar * S)).topRows(3);
    INFO("start " << start);
    CHECK(relativeError(first, -K[start]) < 1e-9);
  }
}

TEST_CASE("riccatiGains converge to the closed-form stationary gain of decoupled scalar systems",
          "[dynamics][lqr]") {
  // Φ = diag(a), Γ = [I; 0]: states 1–3 each driven by one input, 4–6 uncontrolled. The scalar
  // DARE p = q + a² p r / (r + b² p) has the positive root of b² p² + (r − q b² − a² r) p − q r =
  // 0, and the gain k = a b p / (r + b² p).
  const Vec6 a = (Vec6() << 1.05, 0.9, 1.0, 0.5, 0.2, 0.1).finished();
  const Vec3 b(0.3, 1.2, 0.05);
  const Vec6 q = (Vec6() << 2, 0.5, 4, 1, 1, 1).finished();
  const Vec3 r(0.7, 3, 0.01);
  Mat63 G = Mat63::Zero();
  for (int i = 0; i < 3; ++i) G(i, i) = b(i);
  const int n = 600;
  const std::vector<FeedbackGain> K =
      riccatiGains(std::vector<Mat6>(n, Mat6(a.asDiagonal())), std::vector<Mat63>(n, G),
                   q.asDiagonal(), r.asDiagonal(), Mat6::Zero());
  for (int i = 0; i < 3; ++i) {
    const double lin = r(i) - q(i) * b(i) * b(i) - a(i) * a(i) * r(i);
    const double p =
        (-lin + std::sqrt(lin * lin + 4 * b(i) * b(i) * q(i) * r(i))) / (2 * b(i) * b(i));
    const double k = a(i) * b(i) * p / (r(i) + b(i) * b(i) * p);
    INFO("input " << i);
    CHECK(K[0](i, i) == Approx(k).epsilon(1e-9));
  }
  CHECK(K[0].rightCols<3>().cwiseAbs().maxCoeff() < 1e-12);  // uncontrolled states: no gain
  FeedbackGain cross = K[0];
  cross(0, 0) = cross(1, 1) = cross(2, 2) = 0;
  CHECK(cross.cwiseAbs().maxCoeff() < 1e-12);  // decoupled: no cross gains
}

TEST_CASE("measuredState is the rigid-body state of the offset point, and trueState inverts it",
          "[dynamics][closed_loop]") {
  std::mt19937 rng(14034);
  const Vehicle vehicle = test::randomVehicle(rng);
  const MeasuredPoint point{Eigen::Vector2d(0.013, -0.021), 0.37};
  for (int k = 0; k < 10; ++k) {
    const Vec6 s = randomPlanarState(rng, vehicle);
    const Vec6 m = measuredState(s, vehicle.lambda(), point);
    CHECK((trueState(m, vehicle.lambda(), point) - s).cwiseAbs().maxCoeff() < 1e-12);
    // The point's position, differentiated along the true motion, moves with the point's
    // pseudovelocities: ṗ = R(θ)(v1, v2), θ̇ = v3 / point.lambda.
    const Vec6 rate = planarRate(vehicle, s, test::randomVoltage(rng));
    const double h = 1e-6;
    const Vec6 dm = (measuredState(s + h * rate, vehicle.lambda(), point) -
                     measuredState(s - h * rate, vehicle.lambda(), point)) /
                    (2 * h);
    const double c = std::cos(m(2)), sn = std::sin(m(2));
    CHECK(dm(0) == Approx(c * m(3) - sn * m(4)).margin(1e-7));
    CHECK(dm(1) == Approx(sn * m(3) + c * m(4)).margin(1e-7));
    CHECK(dm(2) == Approx(m(5) / point.lambda).margin(1e-7));
  }
}

TEST_CASE("referenceAt interpolates linearly with the heading unwrapped",
          "[dynamics][closed_loop]") {
  FeedbackReference r;
  r.t = {0, 1};
  r.states = {Vec6::Zero(), Vec6::Zero()};
  r.states[0](2) = kPi - 0.1;
  r.states[1](2) = -kPi + 0.1;  // 0.2 rad on, across ±π
  r.controls = {Vec3(1, 2, 3), Vec3(3, 2, 1)};
  r.gains = {FeedbackGain::Zero(), FeedbackGain::Constant(2)};
  r.voltage_limit = 2.5;
  const ReferencePoint p = referenceAt(r, 0.25);
  CHECK(p.state(2) == Approx(kPi - 0.05));
  CHECK((p.control - Vec3(1.5, 2, 2.5)).norm() < 1e-15);
  CHECK(p.gain(1, 4) == Approx(0.5));
  // The law clamps: U_ff + K e = (1.5, 2, 2.5) + 0.5 · Σe with e = (0.2, 0, …): 1.6, 2.1, 2.6
  // → 2.5.
  Vec6 measured = p.state;
  measured(0) -= 0.2;
  const Vec3 U = feedbackVoltage(r, 0.25, measured);
  CHECK(U(0) == Approx(1.6));
  CHECK(U(1) == Approx(2.1));
  CHECK(U(2) == 2.5);
  // A heading error across ±π is the short way round.
  CHECK(trackingError(r.states[1], r.states[0])(2) == Approx(0.2));
}

TEST_CASE(
    "the closed loop of the exact vehicle tracks a motion to 1 mm and removes an initial error",
    "[dynamics][closed_loop]") {
  const Vehicle vehicle(paperSymmetricParams());
  // A motion of the vehicle: its open-loop response to smooth voltages, knots every 20 ms.
  FeedbackReference r;
  const int n = 151;
  for (int k = 0; k < n; ++k) {
    const double t = 0.02 * k;
    r.t.push_back(t);
    r.controls.push_back(
        Vec3(20 * std::sin(1.3 * t), 15 * std::cos(0.9 * t) - 6, 12 * std::sin(2.1 * t + 0.4)));
  }
  SimulationOptions open;
  open.t_end = r.t.back();
  open.breakpoints = r.t;
  const SimulationResult motion =
      simulate(vehicle, SimState::Zero(), 0, tableControl(r.t, r.controls, false), {}, open);
  for (double t : r.t) {
    const auto j = static_cast<std::size_t>(std::lround(t / open.sample_interval));
    REQUIRE(motion.t[j] == Approx(t).margin(1e-12));
    r.states.push_back(motion.states[j].head<6>());
  }
  REQUIRE(r.states.back().head<2>().norm() > 0.1);  // it goes somewhere
  r.gains = trackingGains(vehicle, r.t, r.states, r.controls, TrackingWeights{});
  r.voltage_limit = 40;
  const MeasuredPoint point{Eigen::Vector2d::Zero(), vehicle.lambda()};

  // At the knots, where the reference is the motion itself (between them it is the linear
  // interpolation of a curved motion).
  auto maxPositionError = [&](const SimulationResult& run, double from) {
    double worst = 0;
    for (std::size_t j = 0; j < run.t.size(); j += 2) {  // samples every 10 ms, knots every 20
      REQUIRE(run.t[j] == Approx(r.t[j / 2]).margin(1e-9));
      if (run.t[j] < from) continue;
      const Vec6 e = trackingError(referenceAt(r, run.t[j]).state,
                                   measuredState(run.states[j].head<6>(), vehicle.lambda(), point));
      worst = std::max(worst, e.head<2>().norm());
    }
    return worst;
  };
  const SimulationResult exact = simulateClosedLoop(vehicle, r, point, r.states[0], {});
  CHECK(maxPositionError(exact, 0) < 1e-3);

  Vec6 off = r.states[0];
  off(0) += 0.03;
  off(1) -= 0.02;
  off(2) += 0.05;
  const SimulationResult recovering = simulateClosedLoop(vehicle, r, point, off, {});
  CHECK(maxPositionError(recovering, 1.5) < 2e-3);  // 36 mm at the start
}

TEST_CASE("trackingGains refuses bad weights and tables", "[dynamics][lqr]") {
  const Vehicle vehicle(paperSymmetricParams());
  TrackingWeights w;
  w.heading = 0;
  const std::vector<double> t{0, 1};
  const std::vector<Vec6> x(2, Vec6::Zero());
  const std::vector<Vec3> U(2, Vec3::Zero());
  CHECK_THROWS_WITH(trackingGains(vehicle, t, x, U, w),
                    "feedback.weights.heading: must be a positive finite number");
  CHECK_THROWS_AS(trackingGains(vehicle, {0}, {Vec6::Zero()}, {Vec3::Zero()}, {}), InputError);
}
