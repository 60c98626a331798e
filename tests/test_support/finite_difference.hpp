#pragma once
// Central finite differences for checking analytic derivatives (header-only).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace omniplan::test {

// ∂f/∂x at x by central differences, step h·max(1, |x_j|) per coordinate. f maps an
// Eigen vector of size N to one of size M.
template <int M, int N, class F>
Eigen::Matrix<double, M, N> centralJacobian(F&& f, const Eigen::Matrix<double, N, 1>& x,
                                            double h = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int j = 0; j < N; ++j) {
    const double step = h * std::max(1.0, std::abs(x(j)));
    Eigen::Matrix<double, N, 1> plus = x, minus = x;
    plus(j) += step;
    minus(j) -= step;
    J.col(j) = (f(plus) - f(minus)) / (plus(j) - minus(j));
  }
  return J;
}

// Second derivatives of a scalar f by central differences (step h).
template <int N, class F>
Eigen::Matrix<double, N, N> centralHessian(F&& f, const Eigen::Matrix<double, N, 1>& x,
                                           double h = 1e-3) {
  Eigen::Matrix<double, N, N> H;
  for (int j = 0; j < N; ++j)
    for (int k = 0; k < N; ++k) {
      auto at = [&](double sj, double sk) {
        Eigen::Matrix<double, N, 1> y = x;
        y(j) += sj * h;
        y(k) += sk * h;
        return f(y);
      };
      H(j, k) = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4 * h * h);
    }
  return H;
}

// max |A − B| / (scale + max |B|): a relative error that tolerates zero entries.
template <class A, class B>
double relativeError(const A& a, const B& b, double scale = 1.0) {
  return (a - b).cwiseAbs().maxCoeff() / (scale + b.cwiseAbs().maxCoeff());
}

}  // namespace omniplan::test
