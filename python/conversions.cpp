// Conversions between Python values and lamina's: JSON, stats, vectors.
#include <cmath>

#include "bindings.hpp"
#include "errors.hpp"

namespace lamina::python {
namespace {

/// Values nest at most this deep, as scene files do (scene/json_text.hpp).
constexpr int kMaxDepth = 64;

std::string type_name(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

template <class Json>
py::object json_to_python(const Json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = value.begin(); it != value.end(); ++it)
        d[py::str(it.key())] = json_to_python(it.value());
      return std::move(d);
    }
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& item : value) l.append(json_to_python(item));
      return std::move(l);
    }
    case nlohmann::json::value_t::string:
      return py::str(value.template get<std::string>());
    case nlohmann::json::value_t::boolean:
      return py::bool_(value.template get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(value.template get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(value.template get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(value.template get<double>());
    default:
      return py::none();
  }
}

}  // namespace

Busy::Busy(SharedSimulation& shared) : shared_(shared) {
  if (shared_.busy.exchange(true))
    usage_error("simulation", "another thread is using this simulation; use it from one at a time");
}

Busy::~Busy() { shared_.busy.store(false); }

nlohmann::json to_json_value(py::handle value, const std::string& where, int depth) {
  const std::string at = where.empty() ? "/" : where;
  if (depth > kMaxDepth)
    usage_error(at, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
  // numpy arrays and scalars become lists and Python numbers first.
  if (py::hasattr(value, "tolist") && !py::isinstance<py::str>(value))
    return to_json_value(value.attr("tolist")(), where, depth + 1);
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    try {
      return value.cast<std::int64_t>();
    } catch (const py::cast_error&) {
      try {
        return value.cast<std::uint64_t>();
      } catch (const py::cast_error&) {
        usage_error(at, "an integer outside the 64-bit range");
      }
    }
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json object = nlohmann::json::object();
    for (const auto& [key, item] : py::reinterpret_borrow<py::dict>(value)) {
      if (!py::isinstance<py::str>(key))
        usage_error(at, "a key of type " + type_name(key) + ", expected strings as keys");
      const std::string name = key.cast<std::string>();
      object[name] = to_json_value(item, where + "/" + name, depth + 1);
    }
    return object;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json array = nlohmann::json::array();
    std::size_t k = 0;
    for (const auto& item : value)
      array.push_back(to_json_value(item, where + "/" + std::to_string(k++), depth + 1));
    return array;
  }
  usage_error(at, "a value of type " + type_name(value) +
                      ", expected a dict, list, str, number, bool or None");
}

py::object to_python(const nlohmann::ordered_json& value) { return json_to_python(value); }
py::object to_python(const nlohmann::json& value) { return json_to_python(value); }

py::dict stats_dict(const FrameStats& stats) {
  py::dict d = to_python(to_json(stats)).cast<py::dict>();
  py::list cuts;
  for (const CutRecord& c : stats.cut_log) {
    py::dict cut;
    cut["layer"] = c.layer;
    cut["point"] = py::make_tuple(c.point.x(), c.point.y());
    cut["direction"] = py::make_tuple(c.direction.x(), c.direction.y());
    cut["ratio"] = c.ratio;
    cut["nodes_added"] = c.nodes_added;
    cut["released_energy"] = c.released_energy;
    cut["dissipated_energy"] = c.dissipated_energy;
    cuts.append(cut);
  }
  d["cut_log"] = cuts;
  return d;
}

Vec3 vec3_from(py::handle value, const std::string& name) {
  py::array_t<double, py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) {
    PyErr_Clear();
    usage_error(name, "got a " + type_name(value) + ", expected 3 numbers");
  }
  if (a.ndim() != 1 || a.shape(0) != 3) {
    std::string shape;
    for (py::ssize_t k = 0; k < a.ndim(); ++k)
      shape += (k ? ", " : "") + std::to_string(a.shape(k));
    usage_error(name, "got an array of shape (" + shape + (a.ndim() == 1 ? "," : "") +
                          "), expected shape (3,)");
  }
  const Vec3 v(a.at(0), a.at(1), a.at(2));
  if (!v.allFinite())
    usage_error(name, "got a value that is not finite, expected 3 finite numbers");
  return v;
}

}  // namespace lamina::python
