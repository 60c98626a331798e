// solveCollocation: the transcription handed to Ipopt through CollocationNlp, with the options
// that fix the solver's path (MUMPS with one ordering, options only from IpoptSettings).
#include "ipopt_adapter.hpp"
#include "ipopt_clock.hpp"
#include "kkt_factorization.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpSolveStatistics.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <mutex>
#include <sstream>

namespace omniplan {

SolveStatus solveStatusOf(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::kConverged;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::kTimeLimit;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolveStatus::kIterationLimit;
    case Ipopt::User_Requested_Stop:
      return SolveStatus::kStopped;
    default:
      return SolveStatus::kFailed;
  }
}

const char* applicationStatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown_Ipopt_Status";
}

bool CollocationNlp::intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iteration,
                                           Ipopt::Number objective,
                                           Ipopt::Number primal_infeasibility, Ipopt::Number,
                                           Ipopt::Number, Ipopt::Number, Ipopt::Number,
                                           Ipopt::Number, Ipopt::Number, Ipopt::Index,
                                           const Ipopt::IpoptData*,
                                           Ipopt::IpoptCalculatedQuantities*) {
  if (on_iteration_) on_iteration_(iteration, objective, primal_infeasibility);
  return true;
}

bool CollocationNlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                                  Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) {
  n = problem_.variables();
  m = problem_.constraints();
  nnz_jac_g = problem_.jacobianNonzeros();
  nnz_h_lag = problem_.hessianNonzeros();
  index_style = C_STYLE;
  return true;
}

bool CollocationNlp::get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u,
                                     Ipopt::Index, Ipopt::Number* g_l, Ipopt::Number* g_u) {
  problem_.bounds(x_l, x_u, g_l, g_u);
  return true;
}

bool CollocationNlp::get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling,
                                            Ipopt::Index, Ipopt::Number* x_scaling,
                                            bool& use_g_scaling, Ipopt::Index,
                                            Ipopt::Number* g_scaling) {
  obj_scaling = 1.0;
  use_x_scaling = use_g_scaling = true;
  problem_.scaling(x_scaling, g_scaling);
  return true;
}

bool CollocationNlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                                        Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m,
                                        bool init_lambda, Ipopt::Number* lambda) {
  if ((init_z || init_lambda) && !(start_duals_ && start_duals_->fits(n, m))) return false;
  if (init_x) std::copy(start_.begin(), start_.begin() + n, x);
  if (init_z) {
    std::copy(start_duals_->lower.begin(), start_duals_->lower.end(), z_L);
    std::copy(start_duals_->upper.begin(), start_duals_->upper.end(), z_U);
  }
  if (init_lambda)
    std::copy(start_duals_->constraints.begin(), start_duals_->constraints.end(), lambda);
  return true;
}

bool CollocationNlp::eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) {
  f = problem_.objective(x);
  return std::isfinite(f);
}

bool CollocationNlp::eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) {
  problem_.objectiveGradient(x, g);
  return true;
}

bool CollocationNlp::eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m,
                            Ipopt::Number* g) {
  problem_.constraintValues(x, g);
  for (Ipopt::Index i = 0; i < m; ++i)
    if (!std::isfinite(g[i])) return false;
  return true;
}

bool CollocationNlp::eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index,
                                Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
                                Ipopt::Number* values) {
  if (values == nullptr)
    problem_.jacobianStructure(rows, cols);
  else
    problem_.jacobianValues(x, values);
  return true;
}

bool CollocationNlp::eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
                            Ipopt::Index, const Ipopt::Number* lambda, bool, Ipopt::Index,
                            Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) {
  if (values == nullptr)
    problem_.hessianStructure(rows, cols);
  else
    problem_.hessianValues(x, obj_factor, lambda, values);
  return true;
}

void CollocationNlp::finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                                       const Ipopt::Number* z_L, const Ipopt::Number* z_U,
                                       Ipopt::Index m, const Ipopt::Number*,
                                       const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                       const Ipopt::IpoptData* data,
                                       Ipopt::IpoptCalculatedQuantities*) {
  best_.assign(x, x + n);
  duals_.lower.assign(z_L, z_L + n);
  duals_.upper.assign(z_U, z_U + n);
  duals_.constraints.assign(lambda, lambda + m);
  objective_ = obj_value;
  // Where the solve's time went: the primal-dual system solves (factorisations, inertia
  // corrections, back-solves) are the linear solver's. TimingStats() is a non-const accessor.
  if (data != nullptr)
    linear_system_time_ = const_cast<Ipopt::IpoptData*>(data)
                              ->TimingStats()
                              .PDSystemSolverTotal()
                              .TotalWallclockTime();
}

double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return double(now.tv_sec) + 1e-9 * double(now.tv_nsec);
}

CollocationSolution solveCollocation(const Map& map, const CollocationSetup& setup,
                                     const CollocationGuess& guess, const IpoptSettings& ipopt) {
  const CollocationTranscription problem(map, setup);
  const CollocationDuals start_duals =
      guess.duals.empty() ? CollocationDuals{} : problem.packDuals(guess.duals);
  const bool warm = start_duals.fits(problem.variables(), problem.constraints());
  Ipopt::SmartPtr<CollocationNlp> nlp = new CollocationNlp(
      problem, problem.pack(guess), ipopt.on_iteration, warm ? &start_duals : nullptr);
  // Debian's sequential MUMPS (with its MPI stub) keeps global state, so `plan`'s parallel
  // refinements take turns with it; held until `app`, and MUMPS with it, is gone.
  std::unique_lock<std::mutex> mumps_turn;
  if (ipopt.linear_solver == LinearSolverKind::Mumps) {
    static std::mutex mumps;
    mumps_turn = std::unique_lock<std::mutex>(mumps);
  }
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& options = *app->Options();
  options.SetIntegerValue("print_level", ipopt.verbose ? 5 : 0);
  options.SetStringValue("sb", "yes");
  options.SetNumericValue("tol", ipopt.tolerance);
  options.SetNumericValue("constr_viol_tol", ipopt.constraint_tolerance);
  options.SetNumericValue("acceptable_tol", 1e-6);
  options.SetNumericValue("acceptable_constr_viol_tol", 1e-6);
  options.SetStringValue("mu_strategy", "adaptive");
  options.SetIntegerValue("max_iter", ipopt.max_iterations);
  options.SetNumericValue("max_cpu_time", ipopt.max_cpu_time);
  if (ipopt.linear_solver == LinearSolverKind::Ldlt) {
    // Our LDLᵀ behind the MA27 hook (kkt_factorization.hpp says why these options).
    kkt::registerKktFactorization();
    kkt::KktOptions kkt_options;
    kkt_options.static_regularisation = ipopt.ldlt_static_regularisation;
    kkt_options.skip_doomed_trial = ipopt.ldlt_skip_doomed_trial;
    kkt::setKktOptionsForThisThread(kkt_options);
    options.SetStringValue("linear_solver", "ma27");
    options.SetStringValue("linear_system_scaling", "none");
    options.SetNumericValue("ma27_pivtol", 1e-8);
    options.SetNumericValue("ma27_pivtolmax", 1e-8);
  } else {
    options.SetStringValue("linear_solver", "mumps");
    // One fixed ordering (AMF): MUMPS's automatic choice switched between AMF and METIS from
    // run to run, and the path of a nonconvex solve depends on the last bits (same seed, same
    // result).
    options.SetIntegerValue("mumps_pivot_order", 2);
  }
  if (warm) options.SetStringValue("warm_start_init_point", "yes");
  if (ipopt.user_scaling) options.SetStringValue("nlp_scaling_method", "user-scaling");
  options.SetStringValue("hessian_approximation", ipopt.exact_hessian ? "exact" : "limited-memory");
  if (ipopt.finite_difference_jacobian)
    options.SetStringValue("jacobian_approximation", "finite-difference-values");
  if (!ipopt.derivative_test.empty()) {
    options.SetStringValue("derivative_test", ipopt.derivative_test);
    options.SetNumericValue("derivative_test_tol", ipopt.derivative_test_tolerance);
    options.SetNumericValue("derivative_test_perturbation", 1e-7);
  }
  if (!ipopt.output_file.empty()) {
    options.SetStringValue("output_file", ipopt.output_file);
    options.SetIntegerValue("file_print_level", 5);
  }

  CollocationSolution solution;
  solution.variables = problem.variables();
  solution.constraints = problem.constraints();
  solution.jacobian_nonzeros = problem.jacobianNonzeros();
  solution.hessian_nonzeros = problem.hessianNonzeros();
  // Options come only from here and `ipopt.options` (never from an ipopt.opt in the working
  // directory, which Initialize() would read).
  std::istringstream options_text(ipopt.options);
  Ipopt::ApplicationReturnStatus status = app->Initialize(options_text);
  if (status != Ipopt::Solve_Succeeded) {
    solution.ipopt_status = applicationStatusName(status);
    return solution;
  }
  kkt::resetKktStatistics();  // per thread: Ipopt runs the factorisation in this one
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = threadCpuSeconds();
  {
    const IpoptClockScope cheap_timers;
    status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  }
  solution.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  solution.solve_cpu_time = threadCpuSeconds() - cpu_start;
  solution.ipopt_status = applicationStatusName(status);
  solution.status = solveStatusOf(status);
  if (Ipopt::IsValid(app->Statistics())) solution.iterations = app->Statistics()->IterationCount();
  problem.unpack(nlp->solution().data(), solution);
  if (nlp->duals().fits(problem.variables(), problem.constraints()))
    solution.duals = problem.meshDuals(nlp->duals(), solution.interval_fractions);
  solution.objective = nlp->objectiveValue();
  solution.linear_system_time = nlp->linearSystemTime();
  if (ipopt.linear_solver == LinearSolverKind::Ldlt) {
    const kkt::KktStatistics counts = kkt::kktStatistics();
    solution.factorizations = counts.factorizations;
    solution.skipped_factorizations = counts.skipped;
    if (counts.breakdowns > 0) solution.linear_solver_error = kkt::lastKktBreakdown();
  }
  return solution;
}

}  // namespace omniplan
