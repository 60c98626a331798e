#pragma once
// Conversions the bindings share (docs/python.md): JSON values to and from Python objects,
// std::vector and Eigen samples to NumPy arrays, and Python arguments to vectors. A value of the
// wrong type raises TypeError; a value of the right type that the library refuses, InputError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "omniplan/dynamics/error.hpp"

namespace omniplan {
struct PathProblem;
}

namespace omniplan::python {

namespace py = pybind11;

// JSON → dict/list/str/int/float/bool/None, every double exactly.
py::object toPython(const nlohmann::json& value);
// dict (str keys), list, tuple, str, int, float, bool, None and NumPy arrays (as lists) → JSON;
// TypeError naming `what` for anything else, ValueError for NaN or infinity (JSON has neither).
nlohmann::json fromPython(py::handle value, const std::string& what);

// A str or os.PathLike as a path; TypeError naming `what` otherwise.
std::string pathString(py::handle value, const std::string& what);
// A dict argument (true) or a path (false).
inline bool isDict(py::handle value) {
  return py::isinstance<py::dict>(value);
}

// A sequence or array of `size` numbers: TypeError when it holds no numbers, InputError naming
// the option `what` when the count is wrong or a number is not finite.
Eigen::VectorXd vectorArgument(py::handle value, Eigen::Index size, const std::string& what);

py::array_t<double> toArray(const std::vector<double>& values);
py::array_t<double> toArray(const Eigen::VectorXd& values);

// Rows of fixed-size vectors as an (n, N) array.
template <int N>
py::array_t<double> rowsToArray(const std::vector<Eigen::Matrix<double, N, 1>>& rows) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(N)});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < N; ++c) view(static_cast<py::ssize_t>(r), c) = rows[r](c);
  return out;
}

// A fixed-size matrix as an (R, C) array.
template <int R, int C>
py::array_t<double> matrixToArray(const Eigen::Matrix<double, R, C>& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(R), static_cast<py::ssize_t>(C)});
  auto view = out.mutable_unchecked<2>();
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) view(r, c) = m(r, c);
  return out;
}

// A Path argument: a path or trajectory file, or a path file's dict (bind_core.cpp).
PathProblem loadPathArgument(const py::object& source);

// One function per binding file, called by the module in this order.
void bindCore(py::module_& m);   // bind_core.cpp: vehicles, maps, trajectories, paths
void bindTools(py::module_& m);  // bind_tools.cpp: reactions, simulate, verify, profiles
void bindPlan(py::module_& m);   // bind_plan.cpp: plan and its result

}  // namespace omniplan::python
