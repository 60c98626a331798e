// The extension module omniplan._omniplan (docs/python.md): its errors, the shipped maps' folder
// and the conversions every binding file uses. The package's __init__.py re-exports it.
#include <pybind11/pybind11.h>

#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

#include "convert.hpp"
#include "omniplan/core/map_io.hpp"
#include "omniplan/core/version.hpp"
#include "omniplan/dynamics/error.hpp"

namespace omniplan::python {

py::object toPython(const nlohmann::json& value) {
  using Type = nlohmann::json::value_t;
  switch (value.type()) {
    case Type::object: {
      py::dict out;
      for (const auto& [key, item] : value.items()) out[py::str(key)] = toPython(item);
      return std::move(out);
    }
    case Type::array: {
      py::list out;
      for (const auto& item : value) out.append(toPython(item));
      return std::move(out);
    }
    case Type::string:
      return py::str(value.get_ref<const std::string&>());
    case Type::boolean:
      return py::bool_(value.get<bool>());
    case Type::number_integer:
      return py::int_(value.get<std::int64_t>());
    case Type::number_unsigned:
      return py::int_(value.get<std::uint64_t>());
    case Type::number_float:
      return py::float_(value.get<double>());
    default:  // null, and the binary type no omniplan JSON holds
      return py::none();
  }
}

nlohmann::json fromPython(py::handle value, const std::string& what) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    if (value.cast<py::int_>() < py::int_(0)) return value.cast<std::int64_t>();
    return value.cast<std::uint64_t>();
  }
  if (py::isinstance<py::float_>(value)) {
    const double x = value.cast<double>();
    if (!std::isfinite(x)) throw py::value_error(what + ": JSON has no NaN or infinity");
    return x;
  }
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) throw py::type_error(what + ": dict keys must be str");
      const std::string name = key.cast<std::string>();
      out[name] = fromPython(item, what + "." + name);
    }
    return out;
  }
  if (py::isinstance<py::array>(value)) return fromPython(value.attr("tolist")(), what);
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json out = nlohmann::json::array();
    std::size_t i = 0;
    for (const auto& item : value)
      out.push_back(fromPython(item, what + "[" + std::to_string(i++) + "]"));
    return out;
  }
  // NumPy scalars (np.float64 is a float already) and other numbers.
  if (py::hasattr(value, "__float__") && py::hasattr(value, "dtype"))
    return fromPython(py::float_(value.cast<py::object>()), what);
  throw py::type_error(what + ": " + std::string(py::str(value.get_type().attr("__name__"))) +
                       " is not a JSON value (dict, list, str, int, float, bool or None)");
}

std::string pathString(py::handle value, const std::string& what) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) {
    const py::object path = py::module_::import("os").attr("fspath")(value);
    if (py::isinstance<py::str>(path)) return path.cast<std::string>();
  }
  throw py::type_error(what + " must be a str, an os.PathLike or a dict, not " +
                       std::string(py::str(value.get_type().attr("__name__"))));
}

Eigen::VectorXd vectorArgument(py::handle value, Eigen::Index size, const std::string& what) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  if (py::isinstance<py::str>(value) || value.is_none())
    throw py::type_error(what + " must be a sequence of " + std::to_string(size) + " numbers");
  const Array array = Array::ensure(value);
  if (!array) {
    PyErr_Clear();
    throw py::type_error(what + " must be a sequence of " + std::to_string(size) + " numbers");
  }
  if (array.ndim() != 1 || array.shape(0) != size)
    throw InputError::option(what, "must hold " + std::to_string(size) + " numbers");
  Eigen::VectorXd out(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    out(i) = array.at(i);
    if (!std::isfinite(out(i))) throw InputError::option(what, "must be finite numbers");
  }
  return out;
}

py::array_t<double> toArray(const std::vector<double>& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

py::array_t<double> toArray(const Eigen::VectorXd& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.data(), values.data() + values.size(), out.mutable_data());
  return out;
}

namespace {

// omniplan.InputError(ValueError): the library's one-line message, and its field and reason.
void registerErrors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() =
      "Invalid input: the library's one line '<field>: <reason>' (str(e)), as the omniplan "
      "program prints it after 'omniplan: ' for a file's field. An option's field is the "
      "keyword's name (plan's 'intervals', not the program's '--nodes'). Attributes: field, "
      "reason, kind ('file' or 'option').";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = py::reinterpret_borrow<py::object>(input_error)(e.what());
      error.attr("field") = e.field();
      error.attr("reason") = e.reason();
      error.attr("kind") = e.kind() == InputError::Kind::kOption ? "option" : "file";
      PyErr_SetObject(input_error.ptr(), error.ptr());
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (TypeError for a bad argument's type, ...)
    } catch (const py::error_already_set&) {
      throw;
    } catch (const std::exception& e) {
      // A bug or a refused call (a trajectory file written from an unverified trajectory).
      PyErr_SetString(PyExc_RuntimeError, printable(e.what()).c_str());
    }
  });
}

}  // namespace

}  // namespace omniplan::python

PYBIND11_MODULE(_omniplan, m) {
  namespace py = pybind11;
  using namespace omniplan::python;
  m.doc() =
      "omniplan: time-optimal, no-overturn trajectory planning for three-wheeled omnivehicles "
      "(docs/python.md).";
  m.attr("__version__") = omniplan::version();
  registerErrors(m);
  m.def(
      "_set_map_dir", [](const std::string& dir) { omniplan::setDefaultMapDir(dir); },
      py::arg("dir"),
      "Sets the folder of the shipped maps (the package calls it at import; OMNIPLAN_MAP_DIR "
      "still wins).");
  m.def("default_map_dir", &omniplan::defaultMapDir,
        "The folder of the shipped maps and vehicles that names resolve in: OMNIPLAN_MAP_DIR "
        "when set, else the one beside the package (share/omniplan/maps).");
  bindCore(m);
  bindTools(m);
  bindPlan(m);
}
