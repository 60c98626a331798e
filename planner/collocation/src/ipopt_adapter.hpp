#pragma once
// The Ipopt TNLP over a CollocationTranscription: Ipopt's callbacks forwarded to the
// transcription's plain-array evaluations, the starting point, and what the solve left behind.
// Private to the stage; solveCollocation (collocation_problem.hpp) drives it.
#include <IpTNLP.hpp>
#include <functional>
#include <vector>

#include "collocation_problem.hpp"

namespace omniplan {

// Ipopt's ApplicationReturnStatus as its enumerator's name.
const char* applicationStatusName(Ipopt::ApplicationReturnStatus status);
// The status as the refinement tells endings apart.
SolveStatus solveStatusOf(Ipopt::ApplicationReturnStatus status);

// Forwards Ipopt's callbacks to a transcription; keeps the last iterate Ipopt reports (the
// start until then) and where the solve's time went.
class CollocationNlp : public Ipopt::TNLP {
 public:
  CollocationNlp(const CollocationTranscription& problem, std::vector<double> start,
                 std::function<void(int, double, double)> on_iteration,
                 const CollocationDuals* start_duals = nullptr)
      : problem_(problem),
        start_(std::move(start)),
        best_(start_),
        start_duals_(start_duals),
        on_iteration_(std::move(on_iteration)) {}

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iteration, Ipopt::Number objective,
                             Ipopt::Number primal_infeasibility, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index,
                              Ipopt::Number* x_scaling, bool& use_g_scaling, Ipopt::Index,
                              Ipopt::Number* g_scaling) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number*, Ipopt::Number*, Ipopt::Index, bool init_lambda,
                          Ipopt::Number*) override;
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override;
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override;
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj_value,
                         const Ipopt::IpoptData* data, Ipopt::IpoptCalculatedQuantities*) override;

  const std::vector<double>& solution() const { return best_; }
  const CollocationDuals& duals() const { return duals_; }
  double objectiveValue() const { return objective_; }
  double linearSystemTime() const { return linear_system_time_; }

 private:
  const CollocationTranscription& problem_;
  std::vector<double> start_;
  std::vector<double> best_;
  const CollocationDuals* start_duals_;  // warm start's multipliers (null: Ipopt's own)
  CollocationDuals duals_;               // the final iterate's
  double objective_ = 0;
  double linear_system_time_ = 0;
  std::function<void(int, double, double)> on_iteration_;
};

}  // namespace omniplan
