#include "omniplan/dynamics/tracking_lqr.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/error.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/model_hessians.hpp"

namespace omniplan {

void validate(const TrackingWeights& w, const char* path) {
  auto positive = [&](double x, const char* field) {
    if (!(std::isfinite(x) && x > 0))
      throw InputError(std::string(path) + "." + field, "must be a positive finite number");
  };
  positive(w.position, "position");
  positive(w.heading, "heading");
  positive(w.speed, "speed");
  positive(w.yaw_speed, "yaw_speed");
  positive(w.voltage, "voltage");
  positive(w.final_factor, "final_factor");
}

Mat6 stateWeight(const TrackingWeights& w) {
  Vec6 scale;
  scale << w.position, w.position, w.heading, w.speed, w.speed, w.yaw_speed;
  return scale.cwiseInverse().cwiseAbs2().asDiagonal();
}

Mat3 controlWeight(const TrackingWeights& w) {
  return Mat3::Identity() / (w.voltage * w.voltage);
}

void planarLinearisation(const Vehicle& vehicle, const Vec6& state, Mat6& A, Mat63& B) {
  const Vec3 v = state.tail<3>();
  A.setZero();
  B.setZero();
  A.block<3, 4>(0, 2) = poseRateJacobian(vehicle, state(2), v);  // over (θ, v1, v2, v3)
  Mat3 dvdot_dv, dvdot_dU;
  vdotJacobian(vehicle, v, dvdot_dv, dvdot_dU);
  A.block<3, 3>(3, 3) = dvdot_dv;
  B.block<3, 3>(3, 0) = dvdot_dU;
}

void discretise(const Mat6& A, const Mat63& B, double h, Mat6& Phi, Mat63& Gamma) {
  Eigen::Matrix<double, 9, 9> M = Eigen::Matrix<double, 9, 9>::Zero();
  M.block<6, 6>(0, 0) = A * h;
  M.block<6, 3>(0, 6) = B * h;
  const Eigen::Matrix<double, 9, 9> E = M.exp();
  Phi = E.block<6, 6>(0, 0);
  Gamma = E.block<6, 3>(0, 6);
}

std::vector<FeedbackGain> riccatiGains(const std::vector<Mat6>& Phi,
                                       const std::vector<Mat63>& Gamma, const Mat6& Q,
                                       const Mat3& R, const Mat6& Q_final,
                                       std::vector<Mat6>* cost_to_go) {
  const std::size_t n = Phi.size();
  std::vector<FeedbackGain> K(n);
  Mat6 P = Q_final;
  if (cost_to_go) cost_to_go->assign(n + 1, Mat6::Zero());
  if (cost_to_go) (*cost_to_go)[n] = P;
  for (std::size_t k = n; k-- > 0;) {
    const Eigen::Matrix<double, 3, 6> GtP = Gamma[k].transpose() * P;
    const Mat3 S = R + GtP * Gamma[k];
    K[k] = S.ldlt().solve(GtP * Phi[k]);
    P = Q + Phi[k].transpose() * P * (Phi[k] - Gamma[k] * K[k]);
    P = 0.5 * (P + P.transpose());  // keeps round-off from making P unsymmetric
    if (cost_to_go) (*cost_to_go)[k] = P;
  }
  return K;
}

std::vector<FeedbackGain> trackingGains(const Vehicle& vehicle, const std::vector<double>& t,
                                        const std::vector<Vec6>& states,
                                        const std::vector<Vec3>& controls,
                                        const TrackingWeights& weights) {
  validate(weights, "feedback.weights");
  const std::size_t n = t.size();
  if (n < 2 || states.size() != n || controls.size() != n)
    throw InputError("feedback", "needs at least 2 knots with one state and control each");
  std::vector<Mat6> Phi(n - 1);
  std::vector<Mat63> Gamma(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    Vec6 mid = 0.5 * (states[k] + states[k + 1]);
    mid(2) = states[k](2) + 0.5 * wrapAngle(states[k + 1](2) - states[k](2));
    Mat6 A;
    Mat63 B;
    planarLinearisation(vehicle, mid, A, B);
    discretise(A, B, t[k + 1] - t[k], Phi[k], Gamma[k]);
  }
  std::vector<FeedbackGain> K =
      riccatiGains(Phi, Gamma, stateWeight(weights), controlWeight(weights),
                   weights.final_factor * stateWeight(weights));
  K.push_back(K.back());
  return K;
}

}  // namespace omniplan
