#pragma once
// Time-varying LQR for tracking a planned motion (docs/feedback.md §1): the model linearised
// about the reference at each knot interval, discretised over the interval, and the backward
// Riccati recursion of the finite-horizon cost
//   J = Σ_{k<n} (δx_kᵀ Q δx_k + δU_kᵀ R δU_k) + δx_nᵀ Q_f δx_n,  δx = x − x_ref, δU = U − U_ff.
// The gains K_k (3×6) give U = U_ff + K_k e with e = x_ref − x (= −δx).
#include <Eigen/Core>
#include <vector>

#include "omniplan/dynamics/types.hpp"
#include "omniplan/dynamics/vehicle.hpp"

namespace omniplan {

using Vec6 = Eigen::Matrix<double, 6, 1>;  // (x, y, θ, v1, v2, v3)
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using FeedbackGain = Eigen::Matrix<double, 3, 6>;  // K: volts per unit of state error

// The weights by Bryson's rule: Q = diag(1/position², 1/position², 1/heading², 1/speed²,
// 1/speed², 1/yaw_speed²), R = I / voltage², Q_f = final_factor · Q. Each scale is the error
// (or the voltage correction) that costs as much as the others.
struct TrackingWeights {
  double position = 0.001;  // m
  double heading = 0.005;   // rad
  double speed = 0.01;      // m/s, of v1 and v2
  double yaw_speed = 0.05;  // of v3 = Λθ̇ (the file's pseudovelocity units)
  double voltage = 1.0;     // V
  double final_factor = 10;
};

// InputError("<path>.<field>", ...) unless every scale is positive and finite.
void validate(const TrackingWeights& weights, const char* path);
Mat6 stateWeight(const TrackingWeights& weights);    // Q
Mat3 controlWeight(const TrackingWeights& weights);  // R

// ẋ = f(x, U) of the planar state (docs/model.md §2–§3) linearised at `state`: A = ∂f/∂x (6×6),
// B = ∂f/∂U (6×3), from poseRateJacobian and vdotJacobian. f is affine in U: neither depends on U.
void planarLinearisation(const Vehicle& vehicle, const Vec6& state, Mat6& A, Mat63& B);

// x_{k+1} = Φ x_k + Γ u_k for ẋ = A x + B u with u held over h: exp([[A, B], [0, 0]] h).
void discretise(const Mat6& A, const Mat63& B, double h, Mat6& Phi, Mat63& Gamma);

// The backward recursion for x_{k+1} = Φ_k x_k + Γ_k u_k, k < n = Phi.size():
// P_n = Q_f; K_k = (R + Γ_kᵀ P_{k+1} Γ_k)⁻¹ Γ_kᵀ P_{k+1} Φ_k; P_k = Q + Φ_kᵀ P_{k+1} (Φ_k − Γ_k
// K_k). Returns K_0 … K_{n−1}; the optimal input is u_k = −K_k x_k. `cost_to_go` (when given) gets
// P_0 … P_n.
std::vector<FeedbackGain> riccatiGains(const std::vector<Mat6>& Phi,
                                       const std::vector<Mat63>& Gamma, const Mat6& Q,
                                       const Mat3& R, const Mat6& Q_final,
                                       std::vector<Mat6>* cost_to_go = nullptr);

// The gains at every knot of a reference with controls linear between knots: interval k is
// linearised at its midpoint state (the knots averaged, θ unwrapped) and discretised over
// t_{k+1} − t_k. One gain per knot; the last knot repeats the last interval's gain.
std::vector<FeedbackGain> trackingGains(const Vehicle& vehicle, const std::vector<double>& t,
                                        const std::vector<Vec6>& states,
                                        const std::vector<Vec3>& controls,
                                        const TrackingWeights& weights);

}  // namespace omniplan
