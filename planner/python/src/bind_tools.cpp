// The one-shot computations (docs/python.md §4): reactions at a state, a simulation under constant
// voltages, a trajectory's verification open and closed loop, and the circle and path profiles
// of `omniplan circle` and `omniplan profile`; and what a robot runs (§5): the trajectory
// sampler and the tracking controller.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "convert.hpp"
#include "omniplan/constraints/input_ranges.hpp"
#include "omniplan/core/closed_loop.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/robustness.hpp"
#include "omniplan/core/tracking_controller.hpp"
#include "omniplan/core/trajectory_sampler.hpp"
#include "omniplan/core/verify.hpp"
#include "omniplan/dynamics/angles.hpp"
#include "omniplan/dynamics/model.hpp"
#include "omniplan/dynamics/parameter_uncertainty.hpp"
#include "omniplan/dynamics/simulate.hpp"
#include "omniplan/dynamics/vehicle_io.hpp"
#include "omniplan/planner/profile_jobs.hpp"

namespace omniplan::python {
namespace {

namespace ranges = input_ranges;

// The range checks name the keyword: errors of `check` become option errors.
template <typename Check>
auto asOption(Check check) {
  try {
    return check();
  } catch (const InputError& e) {
    throw InputError::option(e.field(), e.reason());
  }
}

Vec3 boundedVec3(const py::object& value, double limit, const std::string& what,
                 const std::string& unit) {
  const Vec3 x = vectorArgument(value, 3, what);
  if (!(x.cwiseAbs().maxCoeff() <= limit))
    throw InputError::option(what,
                             fmt::format("must be 3 numbers in [-{0:g}, {0:g}] {1}", limit, unit));
  return x;
}

py::array_t<double> reactionsAt(const Vehicle& vehicle, const py::object& v, const py::object& u) {
  const Vec3 N = reactions(vehicle, boundedVec3(v, ranges::kMaxSpeed, "v", "m/s"),
                           boundedVec3(u, ranges::kMaxVoltage, "u", "V"));
  if (!N.allFinite()) throw InputError::option("v", "the reactions at this state are not finite");
  return toArray(Eigen::VectorXd(N));
}

py::object simulateConstant(const Vehicle& vehicle, const py::object& state, const py::object& u,
                            double duration, bool samples, double sample_interval) {
  const Eigen::VectorXd x = vectorArgument(state, 6, "state");
  const Vec3 U = boundedVec3(u, ranges::kMaxVoltage, "u", "V");
  if (!(duration > 0 && duration <= 1e5))
    throw InputError::option("duration", "must be in (0, 1e5] s");
  if (!(sample_interval > 0 && std::isfinite(sample_interval)))
    throw InputError::option("sample_interval", "must be a positive number of seconds");
  SimState initial = SimState::Zero();
  initial.head<6>() = x;
  SimulationOptions options;
  options.t_end = duration;
  options.sample_interval = samples ? std::min(sample_interval, duration) : duration;
  SimulationResult r;
  {
    py::gil_scoped_release release;
    r = simulate(vehicle, initial, 0.0, constantControl(U), {}, options);
  }
  const SimState& end = r.states.back();
  py::array_t<double> final_state = toArray(Eigen::VectorXd(end.head<6>()));
  if (!samples) return std::move(final_state);
  std::vector<Vec6> states;
  std::vector<Vec3> reaction_rows;
  for (const SimState& s : r.states) {
    states.push_back(s.head<6>());
    reaction_rows.push_back(reactions(vehicle, s.segment<3>(3), U));
  }
  py::dict out;
  out["t"] = toArray(r.t);
  out["states"] = rowsToArray<6>(states);
  out["reactions"] = rowsToArray<3>(reaction_rows);
  return std::move(out);
}

void bindDynamics(py::module_& m) {
  m.def("reactions", &reactionsAt, py::arg("vehicle"), py::arg("v"), py::arg("u"),
        "The normal wheel reactions N (3,) [N] at pseudovelocities v = (v1, v2, v3) (v3 = Λθ̇) "
        "and voltages u [V]: `omniplan reactions VEHICLE --v ... --u ... --json`'s 'N', to "
        "the last digit.");
  m.def("simulate", &simulateConstant, py::arg("vehicle"), py::arg("state"), py::arg("u"),
        py::arg("duration"), py::arg("samples") = false, py::arg("sample_interval") = 0.01,
        "Simulates the vehicle (adaptive Dormand–Prince, docs/model.md) from state (x, y, θ, "
        "v1, v2, v3) under constant voltages u for `duration` s → the final state (6,); with "
        "samples=True a dict of 't' (n,), 'states' (n, 6) and 'reactions' (n, 3) every "
        "sample_interval s instead. Releases the GIL.");
}

py::dict verifyOpenLoop(const Map& map, const Trajectory& trajectory) {
  VerificationReport report;
  {
    py::gil_scoped_release release;
    report = verifyTrajectory(map, trajectory);
  }
  return toPython(report.toJson());
}

// `omniplan verify TRAJ --json`'s object, without its "trajectory" file name.
py::dict verifyClosedLoop(const Map& map, const Trajectory& trajectory,
                          const py::object& uncertainty, std::size_t samples, unsigned long seed) {
  RobustnessOptions checks;
  if (!uncertainty.is_none())
    checks.uncertainty = parseUncertainty(fromPython(uncertainty, "uncertainty"), "uncertainty");
  checks.open_loop = false;
  checks.samples = samples;
  checks.seed = seed;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    const RobustnessReport robustness = checkRobustness(map, trajectory, checks);
    j = robustness.closed_loop->toJson();
    j["map"] = map.name;
    j["uncertainty"] = toJson(robustness.uncertainty);
    j["vertices"] = robustness.vertices;
    j["samples"] = robustness.samples;
    j["seed"] = seed;
  }
  return toPython(j);
}

void bindVerify(py::module_& m) {
  m.def("verify", &verifyOpenLoop, py::arg("map"), py::arg("trajectory"),
        "Dense open-loop verification (docs/planning.md §5): replays the trajectory's voltages "
        "from its start and checks every constraint of the map at least every 1 ms → the "
        "report as a dict (its 'passed' says the verdict). Releases the GIL.");
  m.def("verify_closed_loop", &verifyClosedLoop, py::arg("map"), py::arg("trajectory"),
        py::arg("uncertainty") = py::none(), py::arg("samples") = kDefaultClosedLoopSamples,
        py::arg("seed") = 1,
        "Closed-loop verification with the trajectory's feedback (docs/feedback.md §3), for the "
        "nominal vehicle, the vertices of the uncertainty box (a dict like the map's block; "
        "default the trajectory's, else the map's) and `samples` random vehicles seeded with "
        "`seed` → `omniplan verify --json`'s dict (without 'trajectory'). Releases the GIL.");
}

// The result of circle() and profile(): the job's status, and when verified the program's
// `--json` object and the profile's samples.
struct ProfileOutcome {
  ProfileJobStatus status = ProfileJobStatus::kNoProfile;
  std::string message;
  nlohmann::json summary;
  std::optional<SpeedProfile> profile;
};

const char* statusName(ProfileJobStatus status) {
  switch (status) {
    case ProfileJobStatus::kVerified:
      return "verified";
    case ProfileJobStatus::kNoProfile:
      return "no_profile";
    default:
      return "verification_failed";
  }
}

py::object profileArrays(const ProfileOutcome& o) {
  if (!o.profile) return py::none();
  const SpeedProfile& p = *o.profile;
  py::dict d;
  d["t"] = toArray(p.t), d["s"] = toArray(p.s), d["rate"] = toArray(p.rate);
  d["accel"] = toArray(p.accel), d["poses"] = rowsToArray<3>(p.poses);
  d["v"] = rowsToArray<3>(p.v), d["controls"] = rowsToArray<3>(p.controls);
  d["reactions"] = rowsToArray<3>(p.reactions);
  return std::move(d);
}

ProfileOutcome circleProfile(const py::object& vehicle_arg, double radius,
                             const std::string& direction, const std::string& heading,
                             double course_angle, double voltage_limit, double margin,
                             std::optional<double> friction, std::optional<double> laps,
                             double uniform_accel, int samples, double knot_interval) {
  // The program's checks (circle_cmd.cpp), under the keywords' names.
  asOption([&] { return ranges::inRange(radius, 1e-3, ranges::kMaxCoordinate, "radius", "m"); });
  if (direction != "ccw" && direction != "cw")
    throw InputError::option("direction", "must be ccw or cw, not '" + direction + "'");
  if (heading != "tangent" && heading != "fixed")
    throw InputError::option("heading", "must be tangent or fixed, not '" + heading + "'");
  asOption([&] {
    return ranges::inRange(course_angle, -ranges::kMaxAngle, ranges::kMaxAngle, "course_angle",
                           "rad");
  });
  asOption([&] { return ranges::voltageLimit(voltage_limit, "voltage_limit", true); });
  if (friction) asOption([&] { return ranges::friction(*friction, "friction"); });
  if (laps && !(*laps > 0 && *laps <= 1000))
    throw InputError::option("laps", "must be in (0, 1000]");
  if (!(uniform_accel > 0 && uniform_accel <= 1000))
    throw InputError::option("uniform_accel", "must be in (0, 1000] rev/s^2");
  if (samples < 8 || samples > 1'000'000)
    throw InputError::option("samples", "must be a whole number in [8, 1000000]");
  asOption([&] { return ranges::inRange(knot_interval, 1e-5, 0.1, "knot_interval", "s"); });
  const Vehicle vehicle =
      vehicle_arg.is_none() ? loadVehicle(defaultMapDir() + "/vehicles/paper_symmetric.json")
      : py::isinstance<Vehicle>(vehicle_arg) ? vehicle_arg.cast<Vehicle>()
                                             : loadVehicle(pathString(vehicle_arg, "vehicle"));
  asOption([&] { return ranges::reactionMargin(margin, vehicle, "margin"); });
  CircleJobInput input;
  input.spec.radius = radius;
  input.spec.clockwise = direction == "cw";
  input.spec.heading = heading == "tangent" ? CircleHeading::Tangent : CircleHeading::Fixed;
  input.spec.course_angle = course_angle;
  input.limits.voltage_limit = voltage_limit;
  input.limits.reaction_margin = margin;
  input.limits.friction = friction;
  input.analysis.uniform_accel = 2 * kPi * uniform_accel;
  input.laps = laps;
  input.lap_options.samples_per_lap = samples;
  input.lap_options.knot_interval = knot_interval;
  py::gil_scoped_release release;
  CircleJobResult r = circleJob(vehicle, input);
  ProfileOutcome out{r.status, r.message, std::move(r.json), std::nullopt};
  if (r.laps && r.status == ProfileJobStatus::kVerified) out.profile = r.laps->profile;
  return out;
}

ProfileOutcome pathProfile(const py::object& path, std::optional<double> voltage_limit,
                           std::optional<double> margin, std::optional<double> friction,
                           std::optional<double> max_speed, std::optional<double> max_yaw_rate,
                           std::optional<double> max_acceleration,
                           std::optional<double> max_yaw_acceleration) {
  if (voltage_limit)
    asOption([&] { return ranges::voltageLimit(*voltage_limit, "voltage_limit", true); });
  if (friction) asOption([&] { return ranges::friction(*friction, "friction"); });
  for (const auto& [cap, name] : {std::pair{&max_speed, "max_speed"},
                                  {&max_yaw_rate, "max_yaw_rate"},
                                  {&max_acceleration, "max_acceleration"},
                                  {&max_yaw_acceleration, "max_yaw_acceleration"}})
    if (*cap) asOption([&] { return ranges::motionCap(**cap, name); });
  PathProblem problem =
      py::isinstance<PathProblem>(path) ? path.cast<PathProblem>() : loadPathArgument(path);
  ProfileLimits& limits = problem.limits;
  if (voltage_limit) limits.voltage_limit = *voltage_limit;
  if (margin)
    limits.reaction_margin =
        asOption([&] { return ranges::reactionMargin(*margin, *problem.vehicle, "margin"); });
  if (friction) limits.friction = *friction;
  if (max_speed) limits.max_speed = max_speed;
  if (max_yaw_rate) limits.max_yaw_rate = max_yaw_rate;
  if (max_acceleration) limits.max_acceleration = max_acceleration;
  if (max_yaw_acceleration) limits.max_yaw_acceleration = max_yaw_acceleration;
  py::gil_scoped_release release;
  ProfileJobResult r = profileJob(problem, {});
  ProfileOutcome out{r.status, r.message, std::move(r.json), std::nullopt};
  if (r.status == ProfileJobStatus::kVerified) out.profile = r.verified.solved.profile;
  return out;
}

void bindProfiles(py::module_& m) {
  py::class_<ProfileOutcome>(m, "ProfileResult",
                             "The outcome of circle() or profile(): a status, never an "
                             "exception, for 'no profile'.")
      .def_property_readonly(
          "status", [](const ProfileOutcome& o) { return statusName(o.status); },
          "'verified', 'no_profile' or 'verification_failed'.")
      .def_property_readonly(
          "verified",
          [](const ProfileOutcome& o) { return o.status == ProfileJobStatus::kVerified; },
          "status == 'verified'.")
      .def_readonly("message", &ProfileOutcome::message, "Why it is not verified ('' when it is).")
      .def_property_readonly(
          "summary",
          [](const ProfileOutcome& o) {
            return o.status == ProfileJobStatus::kVerified ? toPython(o.summary) : py::none();
          },
          "The program's `--json` object (None unless verified).")
      .def_property_readonly("profile", &profileArrays,
                             "The speed profile's knots as arrays: 't', 's', 'rate' (ṡ), "
                             "'accel', 'poses' (n, 3), 'v', 'controls', 'reactions' (n, 3); None "
                             "unless verified (circle: only with laps).")
      .def("__repr__", [](const ProfileOutcome& o) {
        return std::string("<omniplan.ProfileResult ") + statusName(o.status) + ">";
      });

  m.def("circle", &circleProfile, py::arg("vehicle") = py::none(), py::arg("radius") = 1.0,
        py::arg("direction") = "ccw", py::arg("heading") = "tangent", py::arg("course_angle") = 0.0,
        py::arg("voltage_limit") = 48.0, py::arg("margin") = 0.0, py::arg("friction") = py::none(),
        py::arg("laps") = py::none(), py::arg("uniform_accel") = 0.04, py::arg("samples") = 2000,
        py::arg("knot_interval") = 2e-3,
        "`omniplan circle` (docs/profiles.md §3): the maximum safe acceleration, steady speed "
        "and, with laps, the minimum-time rest-to-rest profile on a circle. vehicle: a file, a "
        "Vehicle or None (the paper's symmetric vehicle); the keywords are the program's "
        "options (uniform_accel in rev/s²; voltage_limit may be math.inf) → ProfileResult.");
  m.def("profile", &pathProfile, py::arg("path"), py::arg("voltage_limit") = py::none(),
        py::arg("margin") = py::none(), py::arg("friction") = py::none(),
        py::arg("max_speed") = py::none(), py::arg("max_yaw_rate") = py::none(),
        py::arg("max_acceleration") = py::none(), py::arg("max_yaw_acceleration") = py::none(),
        "`omniplan profile` (docs/profiles.md §4): the minimum-time rest-to-rest speed profile "
        "along a Path (or a path or trajectory file, or a path dict); the keywords override "
        "the file's limits as the program's options do → ProfileResult.");
}

py::dict sampleDict(const TrajectorySample& s) {
  py::dict d;
  d["t"] = s.t;
  d["state"] = toArray(Eigen::VectorXd(s.state));
  d["control"] = toArray(Eigen::VectorXd(s.control));
  d["gain"] = matrixToArray<3, 6>(s.gain);
  d["pose_rate"] = toArray(Eigen::VectorXd(s.pose_rate));
  d["wheel_rates"] = toArray(Eigen::VectorXd(s.wheel_rates));
  d["reactions"] = toArray(Eigen::VectorXd(s.reactions));
  return d;
}

// Samples as stacked arrays: 't' (n,), 'states' (n, 6), 'gains' (n, 3, 6), the others (n, 3).
py::dict samplesDict(const std::vector<TrajectorySample>& samples) {
  std::vector<double> t;
  std::vector<Vec6> states;
  std::vector<Vec3> controls, pose_rates, wheel_rates, reactions;
  const auto n = static_cast<py::ssize_t>(samples.size());
  py::array_t<double> gains({n, py::ssize_t{3}, py::ssize_t{6}});
  auto view = gains.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const TrajectorySample& s = samples[static_cast<std::size_t>(k)];
    t.push_back(s.t);
    states.push_back(s.state);
    controls.push_back(s.control);
    pose_rates.push_back(s.pose_rate);
    wheel_rates.push_back(s.wheel_rates);
    reactions.push_back(s.reactions);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 6; ++c) view(k, r, c) = s.gain(r, c);
  }
  py::dict d;
  d["t"] = toArray(t);
  d["states"] = rowsToArray<6>(states);
  d["controls"] = rowsToArray<3>(controls);
  d["gains"] = gains;
  d["pose_rates"] = rowsToArray<3>(pose_rates);
  d["wheel_rates"] = rowsToArray<3>(wheel_rates);
  d["reactions"] = rowsToArray<3>(reactions);
  return d;
}

void bindSampler(py::module_& m) {
  using S = TrajectorySampler;
  py::class_<S>(m, "TrajectorySampler",
                "A trajectory at any time, interpolated as the verification and the closed loop "
                "read it (docs/feedback.md §7): state, U_ff, gain, rates, wheel rates, N_i.")
      .def(py::init<Trajectory>(), py::arg("trajectory"),
           "InputError when the trajectory's tables are not one row per time or have fewer "
           "than 2 times.")
      .def(
          "sample", [](const S& s, double t) { return sampleDict(s.sample(t)); }, py::arg("t"),
          "The sample at t [s], held outside [start_time, end_time]: a dict of 't', 'state' "
          "(6,), 'control' (3,) U_ff, 'gain' (3, 6), 'pose_rate' (3,), 'wheel_rates' (3,) and "
          "'reactions' (3,).")
      .def(
          "sample_at_rate",
          [](const S& s, double rate_hz) {
            std::vector<TrajectorySample> samples;
            {
              py::gil_scoped_release release;
              samples = s.samplesAtRate(rate_hz);
            }
            return samplesDict(samples);
          },
          py::arg("rate_hz"),
          "Samples at start_time, start_time + 1/rate_hz, ... and end_time, stacked: 't' (n,), "
          "'states' (n, 6), 'controls', 'pose_rates', 'wheel_rates', 'reactions' (n, 3), "
          "'gains' (n, 3, 6). InputError('rate: ...') unless 0 < rate_hz and n <= 10^7.")
      .def(
          "samples_at_knots", [](const S& s) { return samplesDict(s.samplesAtKnots()); },
          "The knots' samples, stacked as sample_at_rate's.")
      .def_property_readonly("start_time", &S::startTime, "t_0 [s].")
      .def_property_readonly("end_time", &S::endTime, "t_n [s].")
      .def_property_readonly("has_feedback", &S::hasFeedback, "The trajectory carries gains.")
      .def_property_readonly("trajectory", &S::trajectory, "The sampled Trajectory (a copy).")
      .def_property_readonly("vehicle", &S::vehicle, "The trajectory's Vehicle.");
}

PlanarState measuredArgument(const py::object& measured) {
  return vectorArgument(measured, 6, "measured");
}

void bindController(py::module_& m) {
  using C = TrackingController;
  py::class_<C>(m, "TrackingController",
                "The trajectory file's feedback law on a robot (docs/feedback.md §7): U = "
                "clamp(U_ff(t) + K(t) e, -U_max, U_max), e = x_ref(t) - x_measured.")
      .def(py::init<const Trajectory&, double>(), py::arg("trajectory"), py::arg("period") = 0.0,
           "InputError('trajectory.feedback: ...') without gains (only refined trajectories have "
           "them). period [s]: how long the robot holds each command; U_ff is then the mean over "
           "[t, t + period]. 0: U_ff(t), the closed-loop verification's law to the bit.")
      .def(
          "command",
          [](const C& c, double t, const py::object& measured) {
            const TrackingCommand cmd = c.command(t, measuredArgument(measured));
            py::dict d;
            d["voltages"] = toArray(Eigen::VectorXd(cmd.voltages));
            d["feedforward"] = toArray(Eigen::VectorXd(cmd.feedforward));
            d["error"] = toArray(Eigen::VectorXd(cmd.error));
            d["saturated"] = cmd.saturated;
            return d;
          },
          py::arg("t"), py::arg("measured"),
          "The command at t [s] for the measured state (x, y, θ, v1, v2, v3) of the file's "
          "centre of mass: a dict of 'voltages' (3,) after the clamp, 'feedforward' (3,), "
          "'error' (6,) and 'saturated' (bool).")
      .def(
          "voltages",
          [](const C& c, double t, const py::object& measured) {
            return toArray(Eigen::VectorXd(c.voltages(t, measuredArgument(measured))));
          },
          py::arg("t"), py::arg("measured"), "command(t, measured)['voltages'] alone (3,).")
      .def_property_readonly("voltage_limit", &C::voltageLimit, "U_max of the clamp [V].")
      .def_property_readonly("period", &C::period, "The hold period [s] (0: none).")
      .def_property_readonly("start_time", &C::startTime, "t_0 [s].")
      .def_property_readonly("end_time", &C::endTime, "t_n [s].");
}

}  // namespace

void bindTools(py::module_& m) {
  bindDynamics(m);
  bindVerify(m);
  bindProfiles(m);
  bindSampler(m);
  bindController(m);
}

}  // namespace omniplan::python
