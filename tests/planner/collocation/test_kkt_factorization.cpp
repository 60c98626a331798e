// The LDLᵀ behind Ipopt's MA27 hook (planner/collocation/src/kkt_factorization.hpp), called through
// the MA27 entry points as Ipopt 3.11's Ma27TSolverInterface calls them, against a dense eigen-
// decomposition; and a refinement with both linear solvers.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "kkt_factorization.hpp"
#include "omniplan/collocation/collocation.hpp"
#include "test_collocation_support.hpp"

using namespace omniplan;

namespace {

using Dense = Eigen::MatrixXd;

// Ipopt's side of MA27 (Ma27TSolverInterface): IKEEP(3N) from MA27AD; IW and A allocated anew
// after MA27AD with 5 × INFO(6) / INFO(5) (never initialised: filled with junk here); the values
// written to A(1:NZ) before each MA27BD; W(MAXFRT) and IW1(NSTEPS) for MA27CD.
struct Ma27Caller {
  int n = 0, nz = 0;
  std::vector<int> irn, icn;  // 1-based
  int icntl[30] = {};
  double cntl[5] = {};
  std::vector<int> ikeep, iw;
  std::vector<double> a;
  int liw = 0, la = 0, nsteps = 0, maxfrt = 0;
  int info[20] = {};

  Ma27Caller(int dimension, std::vector<int> rows, std::vector<int> columns)
      : n(dimension),
        nz(static_cast<int>(rows.size())),
        irn(std::move(rows)),
        icn(std::move(columns)) {
    kkt::ma27id(icntl, cntl);
    icntl[0] = icntl[1] = 0;  // as Ipopt: no messages
  }
  int analyse() {
    liw = static_cast<int>(2.0 * (2 * nz + 3 * n + 1));
    iw.assign(liw, 0x5a5a5a5a);
    ikeep.assign(3 * n, -7);
    std::vector<int> iw1(2 * n);
    int iflag = 0;
    double ops = 0;
    kkt::ma27ad(&n, &nz, irn.data(), icn.data(), iw.data(), &liw, ikeep.data(), iw1.data(), &nsteps,
                &iflag, icntl, cntl, info, &ops);
    if (info[0] != 0) return info[0];
    liw = 5 * info[5];
    iw.assign(liw, 0x5a5a5a5a);  // a fresh array: what MA27AD left in IW is gone
    la = std::max(nz, 5 * info[4]);
    a.assign(la, std::numeric_limits<double>::quiet_NaN());
    return 0;
  }
  // INFO(1); INFO(15) in negatives.
  int factorise(const std::vector<double>& values, int& negatives) {
    std::copy(values.begin(), values.end(), a.begin());
    std::vector<int> iw1(2 * n);
    cntl[0] = 1e-8;  // Ipopt's ma27_pivtol
    kkt::ma27bd(&n, &nz, irn.data(), icn.data(), a.data(), &la, iw.data(), &liw, ikeep.data(),
                &nsteps, &maxfrt, iw1.data(), icntl, cntl, info);
    negatives = info[14];
    return info[0];
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    Eigen::VectorXd x = b;
    std::vector<double> w(maxfrt);
    std::vector<int> iw1(std::max(nsteps, 1));
    kkt::ma27cd(&n, a.data(), &la, iw.data(), &liw, w.data(), &maxfrt, x.data(), iw1.data(),
                &nsteps, icntl, cntl);
    return x;
  }
};

// A saddle-point matrix [H Jᵀ; J −δI] with H symmetric indefinite (n_x × n_x, a band and a few
// random couplings) and J (m × n_x) sparse; rank_deficit rows of J copy others.
Dense kktMatrix(std::mt19937& rng, int nx, int m, double delta, int rank_deficit) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::uniform_int_distribution<int> column(0, nx - 1);
  Dense H = Dense::Zero(nx, nx);
  for (int i = 0; i < nx; ++i) {
    H(i, i) = 2 * value(rng);
    if (i + 1 < nx) H(i, i + 1) = H(i + 1, i) = value(rng);
  }
  for (int e = 0; e < nx; ++e) {
    const int i = column(rng), j = column(rng);
    const double v = value(rng);
    H(i, j) += v;
    if (i != j) H(j, i) += v;
  }
  Dense J = Dense::Zero(m, nx);
  for (int r = 0; r < m; ++r) {
    J(r, r % nx) = 1 + value(rng);
    for (int e = 0; e < 3; ++e) J(r, column(rng)) = value(rng);
  }
  for (int r = 0; r < rank_deficit && r + 1 < m; ++r) J.row(m - 1 - r) = J.row(r);
  Dense K = Dense::Zero(nx + m, nx + m);
  K.topLeftCorner(nx, nx) = H;
  K.bottomLeftCorner(m, nx) = J;
  K.topRightCorner(nx, m) = J.transpose();
  K.bottomRightCorner(m, m) = -delta * Dense::Identity(m, m);
  return K;
}

// K in 1-based triplets of one triangle (lower or upper), every diagonal entry present (as
// Ipopt's, whose δ_w / δ_c entries are always there) unless it is zero and drop_zero_diagonal,
// some entries split into two summands (duplicates).
void triplets(const Dense& K, bool upper, bool drop_zero_diagonal, std::mt19937& rng,
              std::vector<int>& rows, std::vector<int>& columns, std::vector<double>& values) {
  std::bernoulli_distribution split(0.3);
  for (int j = 0; j < K.cols(); ++j)
    for (int i = j; i < K.rows(); ++i) {
      const double v = K(i, j);
      if (v == 0 && (i != j || drop_zero_diagonal)) continue;
      const int r = upper ? j + 1 : i + 1, c = upper ? i + 1 : j + 1;
      if (split(rng)) {
        rows.insert(rows.end(), {r, r});
        columns.insert(columns.end(), {c, c});
        values.insert(values.end(), {0.25 * v, 0.75 * v});
      } else {
        rows.push_back(r);
        columns.push_back(c);
        values.push_back(v);
      }
    }
}

struct Inertia {
  int negative = 0, zero = 0;
};
Inertia denseInertia(const Dense& K) {
  const Eigen::SelfAdjointEigenSolver<Dense> eigen(K);
  const double scale = eigen.eigenvalues().cwiseAbs().maxCoeff();
  Inertia inertia;
  for (int i = 0; i < K.rows(); ++i) {
    if (std::abs(eigen.eigenvalues()(i)) <= 1e-10 * scale)
      ++inertia.zero;
    else if (eigen.eigenvalues()(i) < 0)
      ++inertia.negative;
  }
  return inertia;
}

// K − 1e-8 on the diagonal entries ≤ 0: the matrix the static regularisation factorises.
Dense regularised(const Dense& K) {
  Dense R = K;
  for (int i = 0; i < K.rows(); ++i)
    if (K(i, i) <= 0) R(i, i) -= kkt::kStaticRegularisation;
  return R;
}

}  // namespace

TEST_CASE("kkt factorisation: inertia and solutions of random KKT matrices, as Ipopt calls it",
          "[planner][kkt]") {
  std::mt19937 rng(13);
  int checked_regular = 0, checked_singular = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int nx = 4 + trial % 17, m = 1 + trial % std::max(1, nx - 1);
    const bool upper = trial % 2 == 1;
    const bool regularise = trial % 3 != 0;
    const bool singular = trial % 4 == 3;  // δ = 0 and repeated rows of J
    const double delta = singular ? 0.0 : (trial % 5 == 0 ? 0.0 : 1e-2);
    const Dense K = kktMatrix(rng, nx, m, delta, singular ? 1 + trial % 3 : 0);
    std::vector<int> rows, columns;
    std::vector<double> values;
    triplets(K, upper, trial % 7 == 2, rng, rows, columns, values);
    Ma27Caller ma27(nx + m, rows, columns);
    ma27.icntl[kkt::kIcntlStaticRegularisation] = regularise ? 1 : 0;
    ma27.icntl[kkt::kIcntlSkipDoomedTrial] = 0;
    INFO("trial " << trial << " nx " << nx << " m " << m << " upper " << upper << " regularise "
                  << regularise << " singular " << singular);
    REQUIRE(ma27.analyse() == 0);
    const Dense factored = regularise ? regularised(K) : K;
    const Inertia expected = denseInertia(factored);
    int negatives = -1;
    const int status = ma27.factorise(values, negatives);
    if (expected.zero > 0) {
      // Singular: a zero pivot (Ipopt then adds δ_c).
      CHECK(status == 3);
      ++checked_singular;
      continue;
    }
    if (denseInertia(K).zero > 0) {
      // Singular, made regular by the static regularisation: the inertia of what it factorised
      // (or a pivot that is still too small).
      CHECK(regularise);
      if (status == 0) CHECK(negatives == expected.negative);
      CHECK((status == 0 || status == 3));
      ++checked_singular;
      continue;
    }
    if (status == 3) {
      // Nonsingular, but without pivoting an exact zero pivot is possible (a zero diagonal
      // reached before its coupling): only without the static regularisation.
      CHECK_FALSE(regularise);
      continue;
    }
    REQUIRE(status == 0);
    CHECK(negatives == expected.negative);
    // Solutions: of the matrix factorised; with the regularisation, of K itself after Ipopt's
    // iterative refinement (residual with K, correction with the factor).
    const Eigen::VectorXd b = Eigen::VectorXd::Random(nx + m);
    const Eigen::VectorXd exact = factored.ldlt().solve(b);
    Eigen::VectorXd x = ma27.solve(b);
    // With δ = 0 the regularised matrix has pivots near −1e-8 (condition ~1e8): looser.
    const double tolerance = regularise && delta == 0 ? 1e-6 : 1e-8;
    CHECK((x - exact).norm() <= tolerance * (1 + exact.norm()));
    if (regularise) {
      const Eigen::VectorXd exact_k = K.fullPivLu().solve(b);
      for (int step = 0; step < 5; ++step) x += ma27.solve(b - K * x);
      CHECK((x - exact_k).norm() <= 1e-8 * (1 + exact_k.norm()));
    }
    ++checked_regular;
  }
  CHECK(checked_regular >= 25);
  CHECK(checked_singular >= 10);
}

TEST_CASE("kkt factorisation: refactorisation, memory requests, breakdowns", "[planner][kkt]") {
  std::mt19937 rng(7);
  const Dense K = kktMatrix(rng, 12, 5, 1e-2, 0);
  std::vector<int> rows, columns;
  std::vector<double> values;
  triplets(K, false, false, rng, rows, columns, values);
  Ma27Caller ma27(17, rows, columns);
  ma27.icntl[kkt::kIcntlSkipDoomedTrial] = 0;
  REQUIRE(ma27.analyse() == 0);
  int negatives = 0;

  SECTION("the same structure with new values, many times") {
    for (int round = 0; round < 5; ++round) {
      std::vector<double> scaled = values;
      Dense Ks = K;
      for (std::size_t t = 0; t < scaled.size(); ++t) scaled[t] *= 1 + 0.1 * round;
      Ks *= 1 + 0.1 * round;
      REQUIRE(ma27.factorise(scaled, negatives) == 0);
      CHECK(negatives == denseInertia(regularised(Ks)).negative);
      const Eigen::VectorXd b = Eigen::VectorXd::Random(17);
      CHECK((ma27.solve(b) - regularised(Ks).ldlt().solve(b)).norm() < 1e-8);
    }
  }
  SECTION("IW or A shorter than asked: INFO(1) = -3 / -4 with the length needed") {
    const int liw = ma27.liw;
    ma27.liw = 10;
    CHECK(ma27.factorise(values, negatives) == -3);
    CHECK(ma27.info[1] > 10);
    CHECK(ma27.info[1] <= liw);
    ma27.liw = liw;
    ma27.iw.assign(liw, 0x5a5a5a5a);  // Ipopt reallocates and calls again
    const int la = ma27.la;
    ma27.la = 10;
    CHECK(ma27.factorise(values, negatives) == -4);
    CHECK(ma27.info[1] > 10);
    ma27.la = la;
    ma27.a.assign(la, std::numeric_limits<double>::quiet_NaN());
    REQUIRE(ma27.factorise(values, negatives) == 0);
    const Eigen::VectorXd b = Eigen::VectorXd::Random(17);
    CHECK((ma27.solve(b) - regularised(K).ldlt().solve(b)).norm() < 1e-8);
  }
  SECTION("a non-finite entry is a breakdown, said where; no stale solution after it") {
    kkt::resetKktStatistics();
    std::vector<double> bad = values;
    bad[3] = std::numeric_limits<double>::infinity();
    CHECK(ma27.factorise(bad, negatives) == kkt::kInfoBreakdown);
    CHECK(ma27.info[1] == 4);
    const std::string what = kkt::lastKktBreakdown();
    CHECK(what.find("(" + std::to_string(rows[3]) + ", " + std::to_string(columns[3]) + ")") !=
          std::string::npos);
    CHECK(what.find("inf") != std::string::npos);
    CHECK(kkt::kktStatistics().breakdowns == 1);
    CHECK(ma27.solve(Eigen::VectorXd::Ones(17)).array().isNaN().all());
    bad[3] = std::numeric_limits<double>::quiet_NaN();
    CHECK(ma27.factorise(bad, negatives) == kkt::kInfoBreakdown);
    REQUIRE(ma27.factorise(values, negatives) == 0);
    CHECK_FALSE(ma27.solve(Eigen::VectorXd::Ones(17)).array().isNaN().any());
  }
  SECTION("MA27AD orders for sparsity: an arrow matrix keeps its dense row last") {
    // Row 1 couples with every other: in the given order L fills completely (n(n−1)/2
    // entries); eliminated last, L has only n − 1 (INFO(7), NRLADU, counts L and D).
    const int size = 60;
    std::vector<int> arrow_rows, arrow_columns;
    for (int k = 1; k <= size; ++k) {
      arrow_rows.push_back(k);
      arrow_columns.push_back(k);
      if (k > 1) {
        arrow_rows.push_back(k);
        arrow_columns.push_back(1);
      }
    }
    Ma27Caller arrow(size, arrow_rows, arrow_columns);
    REQUIRE(arrow.analyse() == 0);
    CHECK(arrow.info[6] - size == size - 1);
  }
  SECTION("MA27AD: N and NZ out of range, indices out of range") {
    Ma27Caller empty(0, {}, {});
    CHECK(empty.analyse() == -1);
    Ma27Caller outside(3, {1, 2, 5}, {1, 2, 1});
    CHECK(outside.analyse() == 1);  // MA27: a warning, the entry ignored (Ipopt stops)
    CHECK(outside.info[1] == 1);
  }
}

TEST_CASE("kkt factorisation: the doomed δ_w = 0 trial is skipped after two rejections",
          "[planner][kkt]") {
  // Ipopt's inertia correction on a sequence of iterations: each new matrix is tried with
  // δ_w = 0 first, then δ_w growing until the inertia is (n_x, m, 0).
  std::mt19937 rng(3);
  const int nx = 10, m = 4, n = nx + m;
  std::vector<Dense> iterations;
  for (int k = 0; k < 12; ++k) {
    Dense K = kktMatrix(rng, nx, m, 0.0, 0);
    // H negative definite (|entries| ≤ 3): δ_w = 0 has the wrong inertia, as on the refinement
    K.topLeftCorner(nx, nx).diagonal().array() -= 6;
    iterations.push_back(K);
  }
  std::vector<int> rows, columns;
  std::vector<double> ignored;
  Dense pattern = Dense::Ones(n, n);  // a common structure: every entry, values may be 0
  triplets(pattern, false, false, rng, rows, columns, ignored);
  auto valuesOf = [&](const Dense& K) {
    std::vector<double> v;
    for (std::size_t t = 0; t < rows.size(); ++t) v.push_back(K(rows[t] - 1, columns[t] - 1));
    // the split entries of `pattern`: both halves carry the entry, once
    for (std::size_t t = 1; t < rows.size(); ++t)
      if (rows[t] == rows[t - 1] && columns[t] == columns[t - 1]) v[t] = 0;
    return v;
  };
  auto run = [&](bool skip, std::vector<int>& first_trial_negatives) {
    Ma27Caller ma27(n, rows, columns);
    ma27.icntl[kkt::kIcntlSkipDoomedTrial] = skip ? 1 : 0;
    REQUIRE(ma27.analyse() == 0);
    kkt::resetKktStatistics();
    for (const Dense& K : iterations) {
      double delta_w = 0;
      for (int attempt = 0;; ++attempt) {
        REQUIRE(attempt < 40);
        Dense trial = K;
        trial.topLeftCorner(nx, nx).diagonal().array() += delta_w;
        int negatives = -1;
        const int status = ma27.factorise(valuesOf(trial), negatives);
        REQUIRE(status == 0);
        if (attempt == 0) first_trial_negatives.push_back(negatives);
        if (negatives == m) {
          const Eigen::VectorXd b = Eigen::VectorXd::Random(n);
          const Eigen::VectorXd exact = regularised(trial).ldlt().solve(b);
          CHECK((ma27.solve(b) - exact).norm() <= 1e-7 * (1 + exact.norm()));
          break;
        }
        if (!(skip && attempt == 0 && negatives == n))  // else: skipped, checked below
          CHECK(denseInertia(regularised(trial)).negative == negatives);
        delta_w = delta_w == 0 ? 1e-4 : 8 * delta_w;
      }
    }
    return kkt::kktStatistics();
  };
  std::vector<int> plain_first, skip_first;
  const kkt::KktStatistics plain = run(false, plain_first);
  const kkt::KktStatistics skipping = run(true, skip_first);
  CHECK(plain.skipped == 0);
  // Iterations 0 and 1 factorise δ_w = 0 and are rejected; then 2 … 8 skip it (7 skips), 9
  // probes it (rejected again), 10 and 11 skip it.
  CHECK(skipping.skipped == 9);
  CHECK(skipping.factorizations == plain.factorizations - 9);
  for (std::size_t k = 0; k < skip_first.size(); ++k) {
    INFO("iteration " << k);
    const bool skipped = k >= 2 && k != 9;
    CHECK(skip_first[k] == (skipped ? n : plain_first[k]));
  }
  SECTION("while skipping, every 8th new matrix is factorised; accepted, it ends the skipping") {
    Ma27Caller ma27(n, rows, columns);
    REQUIRE(ma27.analyse() == 0);
    kkt::resetKktStatistics();
    int negatives = 0;
    auto iterate = [&](const Dense& K) {  // first trial, then a δ_w that is always enough
      const int first = ma27.factorise(valuesOf(K), negatives);
      REQUIRE(first == 0);
      const int first_negatives = negatives;
      if (negatives == m) return first_negatives;
      Dense shifted = K;
      shifted.topLeftCorner(nx, nx).diagonal().array() += 100;
      REQUIRE(ma27.factorise(valuesOf(shifted), negatives) == 0);
      REQUIRE(negatives == m);
      return first_negatives;
    };
    CHECK(iterate(iterations[0]) != m);  // rejected, factorised
    CHECK(iterate(iterations[1]) != m);  // rejected, factorised
    CHECK(kkt::kktStatistics().skipped == 0);
    for (int k = 2; k < 8; ++k) CHECK(iterate(iterations[k]) == n);  // skipped
    // A skipped factor is never solved with by Ipopt; if it were: NaN, not the last solution.
    REQUIRE(ma27.factorise(valuesOf(iterations[8]), negatives) == 0);
    CHECK(negatives == n);
    CHECK(ma27.solve(Eigen::VectorXd::Ones(n)).array().isNaN().all());
    CHECK(iterate(iterations[8]) != m);  // the retrial; the first trial is still skipped
    CHECK(kkt::kktStatistics().skipped == 7);
    // The 8th new matrix is factorised: a convex one, accepted (δ_w = 0 works again) ...
    Dense convex = iterations[10];
    convex.topLeftCorner(nx, nx).diagonal().array() += 100;
    CHECK(iterate(convex) == m);
    CHECK(kkt::kktStatistics().skipped == 7);
    // ... so the next new matrix is factorised again.
    CHECK(iterate(iterations[11]) == denseInertia(regularised(iterations[11])).negative);
    CHECK(kkt::kktStatistics().skipped == 7);
  }
}

TEST_CASE("refinement: ldlt and MUMPS find the same minimum time", "[planner][kkt][collocation]") {
  const Map map = test::collocationTestMap(true, false);
  const Trajectory initial = test::straightInitialTrajectory(map, 8.0, 81);
  RefinementOptions options;
  options.intervals = 24;
  options.linear_solver = LinearSolverKind::Mumps;
  const RefinementResult mumps = refineTrajectory(map, initial, options);
  options.linear_solver = LinearSolverKind::Ldlt;
  const RefinementResult ldlt = refineTrajectory(map, initial, options);
  INFO(mumps.message << " / " << ldlt.message);
  REQUIRE(mumps.success());
  REQUIRE(ldlt.success());
  CHECK(mumps.linear_solver == "mumps");
  CHECK(ldlt.linear_solver == "ldlt");
  CHECK_FALSE(ldlt.mumps_fallback);
  CHECK(ldlt.trajectory.verification["refinement"]["linear_solver"] == "ldlt");
  CHECK(ldlt.rounds.front().factorizations > ldlt.rounds.front().iterations);
  CHECK(mumps.rounds.front().factorizations == 0);
  CHECK(ldlt.trajectory.duration() == Approx(mumps.trajectory.duration()).epsilon(0.01));
  WARN("T mumps " << mumps.trajectory.duration() << " s (" << mumps.iterations
                  << " iterations), ldlt " << ldlt.trajectory.duration() << " s ("
                  << ldlt.iterations << " iterations, " << ldlt.rounds.front().factorizations
                  << " factorisations, " << ldlt.rounds.front().skipped_factorizations
                  << " skipped)");

  SECTION("a failed ldlt solve is retried once with MUMPS, and said so") {
    options.ldlt_ipopt_options = "max_iter 2";  // the ldlt solve cannot succeed
    const RefinementResult retried = refineTrajectory(map, initial, options);
    INFO(retried.message);
    REQUIRE(retried.success());
    CHECK(retried.mumps_fallback);
    CHECK(retried.linear_solver == "mumps");
    CHECK(retried.fallback_reason.find("Maximum_Iterations_Exceeded") != std::string::npos);
    CHECK(retried.rounds.front().ldlt_failure == "Maximum_Iterations_Exceeded");
    CHECK(retried.trajectory.verification["refinement"]["mumps_fallback"] == true);
    CHECK(retried.trajectory.duration() == Approx(mumps.trajectory.duration()).epsilon(1e-6));
  }
}
