#pragma once
// The collocation mesh: point times of a mesh, bisection of intervals, and the replay error per
// interval that tells the mesh policy where the nodes and the replay drift apart.
#include <set>
#include <vector>

#include "collocation_problem.hpp"

namespace omniplan {

// Normalised time s ∈ [0, 1] of every point (knots and midpoints) of a mesh.
std::vector<double> pointTimes(const std::vector<double>& fractions);

// Index k with t[k] ≤ time < t[k+1] (clamped to the table).
std::size_t segmentOf(const std::vector<double>& t, double time);

// Replays each interval's piecewise-linear voltages (knot, midpoint, knot) with classical RK4
// from the knot state: per interval, the largest deviation from the collocation states at the
// midpoint and the next knot, in a state-scaled norm (m, rad, m/s alike).
std::vector<double> intervalReplayErrors(const Vehicle& vehicle,
                                         const std::vector<CollocationPoint>& points,
                                         const std::vector<double>& fractions, double duration);

// Splits the marked intervals in two; the old midpoint becomes a knot, the new midpoints come
// from the HS interpolant (states) and linear interpolation (voltages).
void bisect(const Vehicle& vehicle, const std::set<int>& marked, std::vector<double>& fractions,
            CollocationGuess& guess, double duration);
// A solution (points, T, multipliers) on another mesh of the same segment: its own points where
// the meshes share them, elsewhere states from the HS interpolant and voltages linear on each
// half interval.
CollocationGuess resampleSolution(const Vehicle& vehicle, const CollocationGuess& from,
                                  const std::vector<double>& from_fractions,
                                  const std::vector<double>& fractions);
// The interval segments (CollocationSetup::interval_segments) after bisect(marked): both halves
// in the segment of the interval split, so every waypoint knot stays a knot.
void bisectSegments(const std::set<int>& marked, std::vector<int>& interval_segments);

}  // namespace omniplan
