// What the binding files share: array conversions, keyword arguments onto an options object,
// and result classes whose fields are registered once (their names listed in FIELDS).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace robodolphin::bind {

namespace py = pybind11;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A flag the C++ loops watch: set() from any thread (e.g. a Ctrl-C handler) makes a running
// sweep take no new points.
struct StopFlag {
  std::atomic<bool> flag{false};
};

inline std::vector<double> vec(const Array& a, std::size_t n, const char* name) {
  if (static_cast<std::size_t>(a.size()) != n)
    throw std::invalid_argument(std::string(name) + " must have " + std::to_string(n) + " entries, got " +
                                std::to_string(a.size()));
  std::vector<double> out(a.data(), a.data() + n);
  for (double v : out)
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(name) + " must be finite (got NaN/inf)");
  return out;
}

inline py::array_t<double> to_array(const std::vector<double>& v, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

inline std::vector<std::string> names(const char* const* p, int n) { return {p, p + n}; }

// A copy of `options` with each keyword argument set as the field of that name.
template <class Options>
Options with_kwargs(const Options& options, const py::kwargs& kwargs, const char* function) {
  py::object o = py::cast(options);
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (key.rfind("_", 0) == 0 || !py::hasattr(o, key.c_str()))
      throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + key + "'");
    py::setattr(o, key.c_str(), item.second);
  }
  return o.cast<Options>();
}

// The same value, as "the same result" means it: NaN (a figure not computed, or undefined) equals
// NaN, lists element by element; anything else by Python's ==.
inline bool same_value(const py::handle& x, const py::handle& y) {
  if (PyFloat_Check(x.ptr()) && PyFloat_Check(y.ptr())) {
    const double a = PyFloat_AS_DOUBLE(x.ptr()), b = PyFloat_AS_DOUBLE(y.ptr());
    return a == b || (std::isnan(a) && std::isnan(b));
  }
  if (PyList_Check(x.ptr()) && PyList_Check(y.ptr())) {
    const py::list a = py::reinterpret_borrow<py::list>(x), b = py::reinterpret_borrow<py::list>(y);
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!same_value(a[i], b[i])) return false;
    return true;
  }
  return x.equal(y);
}

// A robot's loads, for either chain (Robot, SpatialRobot): every load, the ones the dynamics
// evaluates (forces, inertia; the switched load always) and the loads vector's entries each active
// load adds to (Load::entries).
template <class R, class Class>
void def_loads(Class& cls) {
  cls.def_property_readonly("loads",
                            [](const R& r) {
                              std::vector<std::string> out;
                              for (const auto& l : r.loads()) out.push_back(l->name());
                              return out;
                            })
      .def_property_readonly("active_loads",
                             [](const R& r) {
                               std::vector<std::string> out;
                               for (const auto& l : r.loads())
                                 if (l->applies_force() || l->adds_inertia() || l.get() == &r.switched())
                                   out.push_back(l->name());
                               return out;
                             })
      .def_property_readonly("load_entries", [](const R& r) {
        py::dict out;
        for (const auto& l : r.loads()) {
          std::vector<int> e;
          if (l->applies_force() || l.get() == &r.switched()) l->entries(r.links(), e);
          if (!e.empty()) out[l->name()] = e;
        }
        return out;
      });
}

// The read-only fields of a bound result class, each defined once: FIELDS lists their names,
// r["name"] reads r.name and keys() lists them (so dict(r) is a snapshot); finish(true) also
// makes == compare every field (for results whose fields are numbers, strings and lists; NaN
// equals NaN: same_value).
template <class T>
class Fields {
 public:
  explicit Fields(py::class_<T>& cls) : cls_(cls) {}
  template <class Getter>
  Fields& add(const char* name, Getter getter) {
    cls_.def_property_readonly(name, getter);
    names_.push_back(name);
    return *this;
  }
  template <class M>
  Fields& member(const char* name, M T::*field) {
    cls_.def_readonly(name, field);
    names_.push_back(name);
    return *this;
  }
  const std::vector<std::string>& names() const { return names_; }
  void finish(bool comparable = false) {
    cls_.attr("FIELDS") = py::tuple(py::cast(names_));
    if (comparable) {
      const std::vector<std::string> fields = names_;
      cls_.def("__eq__", [fields](py::object a, py::object b) {
        if (!py::isinstance<T>(b)) return false;
        for (const std::string& f : fields)
          if (!same_value(a.attr(f.c_str()), b.attr(f.c_str()))) return false;
        return true;
      });
      cls_.attr("__hash__") = py::none();
    }
    const std::vector<std::string> known = names_;
    cls_.def("__getitem__", [known](py::object self, const std::string& key) {
      if (std::find(known.begin(), known.end(), key) == known.end()) throw py::key_error(key);
      return self.attr(key.c_str());
    });
    cls_.def("keys", [known](py::object) { return known; });
  }

 private:
  py::class_<T>& cls_;
  std::vector<std::string> names_;
};

void bind_model(py::module_& m);
void bind_robot(py::module_& m);
void bind_actuators(py::module_& m);
void bind_simulation(py::module_& m);
void bind_spatial(py::module_& m);
void bind_env(py::module_& m);
void bind_cpg(py::module_& m);      // bind_cpg.cpp: the CPG and the feedback controllers
void bind_heading(py::module_& m);  // bind_heading.cpp: heading control of a spatial chain

}  // namespace robodolphin::bind
