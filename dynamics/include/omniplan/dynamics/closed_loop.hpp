#pragma once
// The feedback law of a trajectory file and its closed-loop simulation (docs/feedback.md §2):
//   U = clamp(U_ff(t) + K(t) e(t), −U_max, U_max),
//   e = (x_ref − x, y_ref − y, wrap(θ_ref − θ), v1_ref − v1, v2_ref − v2, v3_ref − v3),
// U_ff and K linear between knots, the reference state the cubic Hermite interpolant of the knots
// and their rates (θ the short way round), the state measured at one body point.
#include <Eigen/Core>
#include <vector>

#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/dynamics/tracking_lqr.hpp"

namespace omniplan {

// Knots of a reference with controls and gains linear between them (or the controls held).
struct FeedbackReference {
  std::vector<double> t;
  std::vector<Vec6> states;
  std::vector<Vec3> controls;  // U_ff
  std::vector<FeedbackGain> gains;
  double voltage_limit = 0;  // U_max of the clamp
  // ẋ = f(x_k, U) at each knot, leaving it (U just after t_k) and arriving (just before): the
  // state between knots is then the cubic Hermite interpolant, as close to the motion as the
  // collocation's own polynomial. Both empty: the chord between knots.
  std::vector<Vec6> departure_rates, arrival_rates;
  bool hold_controls = false;  // controls[k] on [t_k, t_{k+1}) (zero-order hold), not linear
};
// The rates of a trajectory's knots for `vehicle`: departure_rates and arrival_rates of
// `reference` from its states and controls (hold_controls read).
void setKnotRates(const Vehicle& vehicle, FeedbackReference& reference);

// InputError("feedback", ...) unless the four tables (and the rates, when given) have one row per
// knot, ≥ 2 knots, t increasing.
void validate(const FeedbackReference& reference);

struct ReferencePoint {
  Vec6 state;
  Vec3 control;
  FeedbackGain gain;
};
// The reference at t (held at the ends outside [t_0, t_n]); at a knot its own rows. Allocates
// nothing.
ReferencePoint referenceAt(const FeedbackReference& reference, double t);
// The mean of U_ff over [t0, t1] (the exact integral of the table, ends held): the feed-forward
// of a loop that holds each command for t1 − t0. Allocates nothing.
Vec3 averageControl(const FeedbackReference& reference, double t0, double t1);
// e = x_ref − x with the heading wrapped to (−π, π].
Vec6 trackingError(const Vec6& reference, const Vec6& measured);
// The law above at (t, measured state).
Vec3 feedbackVoltage(const FeedbackReference& reference, double t, const Vec6& measured);

// Where the state is measured: the body point P = S + offset (platform frame (ξ, η)) of a
// vehicle whose centre of mass is S, with v3 = lambda · θ̇. For the file's own vehicle offset = 0
// and lambda = its Λ; a perturbed vehicle is measured at the file's centre of mass.
struct MeasuredPoint {
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // m
  double lambda = 1;                                 // Λ of the measured pseudovelocity v3
};
// The state of P (position, course, pseudovelocities of P) from that of S; true_lambda is the
// true vehicle's Λ. Rigid body: ṗ = ṡ + θ̇ × offset.
Vec6 measuredState(const Vec6& true_state, double true_lambda, const MeasuredPoint& point);
// Its inverse: the state of S whose point P has the state `measured`.
Vec6 trueState(const Vec6& measured, double true_lambda, const MeasuredPoint& point);

// The closed loop of `vehicle` (the true one) under the law, from the true state whose measured
// point starts at `measured_initial`, over [t_0, t_n] of the reference; the knots are breakpoints.
// The returned states are the true vehicle's (measure them with measuredState).
SimulationResult simulateClosedLoop(const Vehicle& vehicle, const FeedbackReference& reference,
                                    const MeasuredPoint& point, const Vec6& measured_initial,
                                    SimulationOptions options);

}  // namespace omniplan
