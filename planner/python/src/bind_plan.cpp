// omniplan.plan (docs/python.md §3): planTrajectory with PlanOptions' fields as keywords, the GIL
// released while it runs, and its result with the summary `omniplan plan --json` prints.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "convert.hpp"
#include "omniplan/core/trajectory_io.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/kinodynamic/ompl_messages.hpp"
#include "omniplan/planner/plan.hpp"
#include "omniplan/planner/plan_summary.hpp"

namespace omniplan::python {
namespace {

using nlohmann::json;

// A keyword's value as the field's type: TypeError for another type, InputError for a negative
// number where the field is unsigned.
template <typename T>
T optionValue(py::handle value, const std::string& name) {
  const auto type_error = [&](const char* expected) {
    return py::type_error("plan(): " + name + " must be " + expected + ", not " +
                          std::string(py::str(value.get_type().attr("__name__"))));
  };
  if constexpr (std::is_same_v<T, bool>) {
    if (!py::isinstance<py::bool_>(value)) throw type_error("a bool");
    return value.cast<bool>();
  } else if constexpr (std::is_integral_v<T>) {
    if (py::isinstance<py::bool_>(value) || !py::isinstance<py::int_>(value))
      throw type_error("an int");
    if (std::is_unsigned_v<T> && value.cast<py::int_>() < py::int_(0))
      throw InputError::option(name, "must be a whole number >= 0");
    try {
      return value.cast<T>();
    } catch (const py::cast_error&) {
      throw InputError::option(name, "is out of range");
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (py::isinstance<py::bool_>(value) ||
        !(py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)))
      throw type_error("a number");
    return value.cast<T>();
  } else {
    if (!py::isinstance<py::str>(value)) throw type_error("a str");
    return value.cast<std::string>();
  }
}

// One keyword of plan(): how it sets its PlanOptions field and what its default is.
struct Keyword {
  std::string name;
  std::function<void(PlanOptions&, py::handle)> set;
  std::function<py::object(const PlanOptions&)> get;
};

template <typename T>
Keyword field(const char* name, T PlanOptions::*member) {
  return {name,
          [member, name](PlanOptions& o, py::handle v) { o.*member = optionValue<T>(v, name); },
          [member](const PlanOptions& o) { return py::cast(o.*member); }};
}

// VerificationOptions' fields by name, for plan(verification={...}).
std::vector<std::pair<const char*, double VerificationOptions::*>> verificationFields() {
  using V = VerificationOptions;
  return {{"resolution", &V::resolution},
          {"reaction_tolerance", &V::reaction_tolerance},
          {"clearance_tolerance", &V::clearance_tolerance},
          {"voltage_tolerance", &V::voltage_tolerance},
          {"friction_tolerance", &V::friction_tolerance},
          {"stop_speed_tolerance", &V::stop_speed_tolerance},
          {"stop_yaw_rate_tolerance", &V::stop_yaw_rate_tolerance},
          {"state_deviation_tolerance", &V::state_deviation_tolerance},
          {"start_tolerance", &V::start_tolerance},
          {"speed_tolerance", &V::speed_tolerance},
          {"yaw_rate_tolerance", &V::yaw_rate_tolerance},
          {"acceleration_tolerance", &V::acceleration_tolerance},
          {"yaw_acceleration_tolerance", &V::yaw_acceleration_tolerance},
          {"heading_tolerance", &V::heading_tolerance}};
}

void setVerification(PlanOptions& o, py::handle value) {
  o.verification = VerificationOptions{};
  if (value.is_none()) return;
  if (!py::isinstance<py::dict>(value)) throw py::type_error("plan(): verification must be a dict");
  const auto fields = verificationFields();
  for (const auto& [key, item] : value.cast<py::dict>()) {
    const std::string name = py::str(key);
    const auto it =
        std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return name == f.first; });
    if (it == fields.end()) {
      std::string known;
      for (const auto& f : fields) known += (known.empty() ? "" : ", ") + std::string(f.first);
      throw InputError::option("verification." + name, "unknown (known: " + known + ")");
    }
    const double x = optionValue<double>(item, "verification." + name);
    if (!(std::isfinite(x) && x >= 0))
      throw InputError::option("verification." + name, "must be a finite number >= 0");
    o.verification.*(it->second) = x;
  }
}

const char* initialGuessName(InitialGuessKind kind) {
  switch (kind) {
    case InitialGuessKind::Shortcut:
      return "shortcut";
    case InitialGuessKind::Retimed:
      return "route";
    default:
      return "resampled";
  }
}

std::vector<Keyword> makeKeywords() {
  using O = PlanOptions;
  const auto none = [](const PlanOptions&) { return py::object(py::none()); };
  return {
      field("planner", &O::planner),
      field("time_limit", &O::time_limit),
      field("seed", &O::seed),
      field("max_iterations", &O::max_iterations),
      field("improvement_iterations", &O::improvement_iterations),
      field("refine", &O::refine),
      field("intervals", &O::intervals),
      field("nodes_from_route", &O::nodes_from_route),
      field("coarse_intervals", &O::coarse_intervals),
      field("refine_time_limit", &O::refine_time_limit),
      {"condition",
       [](O& o, py::handle v) {
         o.condition = reactionConstraintFromName(optionValue<std::string>(v, "condition"));
       },
       [](const O& o) { return py::cast(reactionConstraintName(o.condition)); }},
      {"linear_solver",
       [](O& o, py::handle v) {
         o.linear_solver =
             parseLinearSolver(optionValue<std::string>(v, "linear_solver"), "linear_solver");
       },
       [](const O& o) { return py::cast(std::string(linearSolverName(o.linear_solver))); }},
      {"initial_guess",
       [](O& o, py::handle v) {
         o.initial_guess =
             parseInitialGuess(optionValue<std::string>(v, "initial_guess"), "initial_guess");
       },
       [](const O& o) { return py::cast(std::string(initialGuessName(o.initial_guess))); }},
      field("routes", &O::routes),
      field("geometric_routes", &O::geometric_routes),
      field("searches_with_geometric", &O::searches_with_geometric),
      field("geometric_search_iterations", &O::geometric_search_iterations),
      field("screen_intervals", &O::screen_intervals),
      field("screen_margin", &O::screen_margin),
      field("jobs", &O::jobs),
      {"uncertainty",
       [](O& o, py::handle v) {
         o.uncertainty.reset();
         if (!v.is_none())
           o.uncertainty = parseUncertainty(fromPython(v, "uncertainty"), "uncertainty");
       },
       none},
      {"verification", &setVerification, none},
      {"feedback_weights",
       [](O& o, py::handle v) {
         o.feedback_weights = TrackingWeights{};
         if (!v.is_none())
           o.feedback_weights =
               trackingWeightsFromJson(fromPython(v, "feedback_weights"), "feedback_weights");
       },
       none},
      field("closed_loop_samples", &O::closed_loop_samples),
      field("closed_loop_rounds", &O::closed_loop_rounds),
  };
}

const std::vector<Keyword>& keywords() {
  static const std::vector<Keyword> table = makeKeywords();
  return table;
}

PlanOptions planOptions(const py::dict& given) {
  PlanOptions o;
  for (const auto& [key, value] : given) {
    const std::string name = py::str(key);
    const auto& table = keywords();
    const auto it =
        std::find_if(table.begin(), table.end(), [&](const Keyword& k) { return k.name == name; });
    if (it == table.end())
      throw py::type_error("plan() got an unexpected keyword argument '" + name + "'");
    it->set(o, value);
  }
  return o;
}

// The keywords in order with their defaults (PlanOptions{}'s), for plan()'s signature.
py::dict planDefaults() {
  const PlanOptions defaults;
  py::dict out;
  for (const Keyword& k : keywords()) out[py::str(k.name)] = k.get(defaults);
  return out;
}

// What plan() returns: the result with the options it ran with (for the summary).
struct PlanRun {
  PlanResult result;
  PlanOptions options;
};

PlanRun runPlan(const Map& map, const py::dict& given) {
  PlanRun run;
  // Not in an aggregate initialiser: there, a planOptions that threw freed memory twice (GCC 12).
  run.options = planOptions(given);
  validate(run.options);  // before the GIL is released: InputError naming the keyword
  py::gil_scoped_release release;
  // OMPL's warnings as one line each on stderr, its informs dropped, as the program does.
  const OmplMessages ompl_messages(std::cerr, false, "omniplan.plan");
  run.result = planTrajectory(map, run.options);
  return run;
}

const char* statusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kVerified:
      return "verified";
    case PlanStatus::kNoSolution:
      return "no_solution";
    default:
      return "verification_failed";
  }
}

template <typename T>
py::object optionalValue(const std::optional<T>& value) {
  return value ? py::cast(*value) : py::object(py::none());
}

py::dict candidateDurations(const RouteCandidate& c) {
  py::dict d;
  const bool solved = c.search.status == KinodynamicStatus::kSolved;
  d["kinodynamic"] = solved ? py::object(py::float_(c.search.trajectory.duration())) : py::none();
  d["screened"] = optionalValue(c.screen_duration);
  d["refined"] = c.refined() ? py::object(py::float_(c.refinement->trajectory.duration()))
                             : py::object(py::none());
  return d;
}

void bindCandidate(py::module_& m) {
  using C = RouteCandidate;
  py::class_<C>(m, "Candidate", "One candidate route of plan() (docs/planning.md §1.2, §1.3).")
      .def_readonly("index", &C::index, "Its position; an OMPL search ran with seed + index.")
      .def_readonly("seed", &C::seed, "The search's seed (0 for a geometric route).")
      .def_readonly("geometric", &C::geometric, "A visibility-graph or grid route, not OMPL's.")
      .def_property_readonly(
          "source", [](const C& c) { return c.geometric ? c.route.planner : "ompl"; },
          "'ompl', 'visibility-graph' or 'grid-search'.")
      .def_readonly("signature", &C::signature, "Its homotopy signature ('' when unsolved).")
      .def_property_readonly("refined", &C::refined,
                             "Its refinement ran and passed dense verification.")
      .def_readonly("chosen", &C::chosen, "Its trajectory is the result's.")
      .def_readonly("skipped", &C::skipped, "Why it was not refined ('' when it was).")
      .def_property_readonly(
          "search_time",
          [](const C& c) {
            return c.geometric ? py::object(py::none()) : py::cast(c.search.planning_time);
          },
          "Wall-clock seconds of its search (None for a geometric route).")
      .def_property_readonly(
          "refinement_status",
          [](const C& c) {
            return c.refinement ? py::cast(c.refinement->ipopt_status) : py::object(py::none());
          },
          "Ipopt's status of its refinement (None when none ran).")
      .def_property_readonly("durations", &candidateDurations,
                             "{'kinodynamic', 'screened', 'refined'}: trajectory durations "
                             "[s], None where there is none.")
      .def("__repr__", [](const C& c) {
        return "<omniplan.Candidate " + std::to_string(c.index) + (c.chosen ? " chosen>" : ">");
      });
}

py::list candidates(const py::object& self) {
  const PlanRun& run = self.cast<const PlanRun&>();
  py::list out;
  for (const RouteCandidate& c : run.result.candidates)
    out.append(py::cast(&c, py::return_value_policy::reference_internal, self));
  return out;
}

void bindResult(py::module_& m) {
  py::class_<PlanRun>(m, "PlanResult",
                      "What plan() returns: a status, never an exception, for "
                      "'no answer'.")
      .def_property_readonly(
          "status", [](const PlanRun& r) { return statusName(r.result.status); },
          "'verified', 'no_solution' or 'verification_failed'.")
      .def_property_readonly(
          "verified", [](const PlanRun& r) { return r.result.status == PlanStatus::kVerified; },
          "status == 'verified'.")
      .def_property_readonly(
          "message", [](const PlanRun& r) { return r.result.message; },
          "Why there is no answer, one line ('' when verified).")
      .def_property_readonly(
          "warning", [](const PlanRun& r) { return r.result.warning; },
          "Why the refinement's trajectory was not kept ('' when it was, or none ran).")
      .def_property_readonly(
          "map_name", [](const PlanRun& r) { return r.result.map_name; }, "The map's name.")
      .def_property_readonly("candidates", &candidates, "Every candidate (Candidate), in order.")
      .def_property_readonly(
          "chosen", [](const PlanRun& r) { return r.result.chosen; },
          "Index of the chosen candidate (-1: none).")
      .def_property_readonly(
          "trajectory",
          [](const PlanRun& r) {
            return r.result.trajectory.t.empty() ? py::object(py::none())
                                                 : py::cast(r.result.trajectory);
          },
          "The trajectory kept (refined, or the search's), None when the search found none; "
          "only a verified one can be saved.")
      .def_property_readonly(
          "verification",
          [](const PlanRun& r) {
            return r.result.trajectory.t.empty() ? py::object(py::none())
                                                 : toPython(r.result.verification.toJson());
          },
          "The trajectory's dense verification report (None without a trajectory).")
      .def_property_readonly(
          "closed_loop",
          [](const PlanRun& r) {
            return r.result.closed_loop ? toPython(r.result.closed_loop->summaryJson())
                                        : py::object(py::none());
          },
          "With an uncertainty block: the closed-loop check's summary (docs/feedback.md §5).")
      .def_property_readonly(
          "summary",
          [](const PlanRun& r) { return toPython(toJson(r.result, r.options, PlanOutputs{})); },
          "The object `omniplan plan --json` prints ('out' and 'report' null).")
      .def("__repr__", [](const PlanRun& r) {
        return std::string("<omniplan.PlanResult ") + statusName(r.result.status) + " on " +
               r.result.map_name + ">";
      });
}

}  // namespace

void bindPlan(py::module_& m) {
  bindCandidate(m);
  bindResult(m);
  m.def("_plan_defaults", &planDefaults, "plan()'s keywords and their defaults, in order.");
  m.def("_plan", &runPlan, py::arg("map"), py::arg("options"),
        "plan() without its signature; use omniplan.plan.");
}

}  // namespace omniplan::python
