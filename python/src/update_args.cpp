// Parses the update keywords (see update_args.hpp).
#include "update_args.hpp"

#include <pybind11/stl.h>

#include <array>
#include <optional>

namespace lode::python {

namespace {

template <class T>
T get(const py::handle& value, const std::string& name, const char* expected) {
  // A bool is an int in Python; an integer option given True is a mistake worth naming.
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (py::isinstance<py::bool_>(value)) throw InvalidInput("update: " + name + ": expected " + expected + ", got a bool");
  }
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw InvalidInput("update: " + name + ": expected " + expected + ", got " +
                       std::string(py::str(py::type::of(value).attr("__name__"))));
  }
}

}  // namespace

UpdateArgs update_args(const py::kwargs& kwargs, bool one_shot) {
  UpdateArgs a;
  UpdateParams& p = a.params;
  int threads = 0;
  std::string units = "m";
  py::object cancel = py::none();
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key);
    if (k == "sample") p.sample_interval = get<double>(value, k, "a number");
    else if (k == "simplify_tolerance") p.simplify_tolerance = get<double>(value, k, "a number");
    else if (k == "corner_angle") p.corner_angle_deg = get<double>(value, k, "a number");
    else if (k == "crossing_tolerance") p.crossing_tolerance = get<double>(value, k, "a number");
    else if (k == "priority") p.crossing_priority = get<bool>(value, k, "a bool");
    else if (k == "direction") {
      if (!value.is_none()) p.direction = get<std::array<double, 3>>(value, k, "three numbers (dx, dy, dz)");
    } else if (k == "max_distance") p.max_distance = get<double>(value, k, "a number");
    else if (k == "rings") {
      const long r = get<long>(value, k, "an integer");
      if (r < 0) throw InvalidInput("update: rings: must be 0 or more");
      p.rings = static_cast<uint32_t>(r);
    } else if (k == "adaptive_rings") p.adaptive_rings = get<bool>(value, k, "a bool");
    else if (k == "adaptive_factor") p.adaptive_factor = get<double>(value, k, "a number");
    else if (k == "energy") {
      const auto e = get<std::string>(value, k, "'laplacian' or 'bilaplacian'");
      if (e != "laplacian" && e != "bilaplacian")
        throw InvalidInput("update: energy: expected 'laplacian' or 'bilaplacian', got '" + e + "'");
      p.energy = e == "bilaplacian" ? Energy::bilaplacian : Energy::laplacian;
    } else if (k == "weights") {
      const auto w = get<std::string>(value, k, "'cotangent' or 'uniform'");
      if (w != "cotangent" && w != "uniform")
        throw InvalidInput("update: weights: expected 'cotangent' or 'uniform', got '" + w + "'");
      p.weights = w == "uniform" ? Weights::uniform : Weights::cotangent;
    } else if (k == "snap_fraction") p.snap_fraction = get<double>(value, k, "a number");
    else if (k == "self_intersections") p.check_self_intersections = get<bool>(value, k, "a bool");
    else if (k == "remesh") p.remesh = get<bool>(value, k, "a bool");
    else if (k == "collapse") p.remesh_collapse = get<bool>(value, k, "a bool");
    else if (k == "repair_rounds") p.repair_rounds = get<int>(value, k, "an integer");
    else if (k == "threads") threads = get<int>(value, k, "an integer");
    else if (k == "units") units = get<std::string>(value, k, "'m' or 'ft'");
    else if (k == "cancel") cancel = py::reinterpret_borrow<py::object>(value);
    else if (one_shot && k == "simplify") p.simplify_ratio = get<double>(value, k, "a number");
    else if (one_shot && k == "simplify_lock_distance") p.simplify_lock_distance = get<double>(value, k, "a number");
    else if (one_shot && k == "reconstruct") a.reconstruct = get<double>(value, k, "a number");
    else
      throw InvalidInput("update: unknown keyword '" + k + "'" +
                         (!one_shot && (k == "simplify" || k == "simplify_lock_distance" || k == "reconstruct")
                              ? " (only lode.update takes it: a resident model keeps its mesh)"
                              : std::string()));
  }
  a.call = call_options(threads, cancel, units);
  p.control = a.call.control();
  return a;
}

}  // namespace lode::python
