// Waveform and _batch: any actuation from its dict (the JSON file format), evaluated vectorised,
// and lists of waveforms run on the C++ thread pool with the GIL released.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "liftoff/batch.hpp"
#include "liftoff/error.hpp"
#include "liftoff/waveform.hpp"

namespace liftoff::python {

namespace {

// A number from any Python object with __float__ (float, int, numpy scalars); TypeError otherwise.
double number(const py::handle& value, const std::string& name) {
  if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value))
    throw py::type_error("waveform " + name + ": expected a number, got " + std::string(py::str(py::type::of(value).attr("__name__"))));
  const double v = PyFloat_AsDouble(value.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    throw py::type_error("waveform " + name + ": expected a number, got " + std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  return v;
}

// A list of numbers from any sequence or 1-d array (not a string).
std::vector<double> numbers(const py::handle& value, const std::string& name) {
  if (py::isinstance<py::str>(value) || !py::isinstance<py::sequence>(value)) {
    if (!py::isinstance<py::array>(value))
      throw py::type_error("waveform " + name + ": expected a list of numbers, got " +
                           std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  std::vector<double> out;
  std::size_t i = 0;
  for (const py::handle item : value) out.push_back(number(item, name + "[" + std::to_string(i++) + "]"));
  return out;
}

// The family's keys: required first, then optional with defaults.
struct Keys {
  std::vector<const char*> required, optional;
};

void check_keys(const py::dict& d, const std::string& family, const Keys& keys) {
  std::set<std::string> known{"family"};
  for (const char* k : keys.required) known.insert(k);
  for (const char* k : keys.optional) known.insert(k);
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw InvalidArgument("waveform: unknown key '" + key + "' for family '" + family + "' (its keys: " + list + ")");
    }
  }
  for (const char* k : keys.required)
    if (!d.contains(k)) throw InvalidArgument("waveform: family '" + family + "' needs the key '" + k + "'");
}

double get(const py::dict& d, const char* key, double fallback) {
  return d.contains(key) ? number(d[key], std::string("'") + key + "'") : fallback;
}

Waveform from_dict(const py::dict& d) {
  if (!d.contains("family")) throw InvalidArgument("waveform: no 'family' key: this is not a waveform");
  const py::object f = d["family"];
  if (!py::isinstance<py::str>(f)) throw py::type_error("waveform 'family': expected a string");
  const std::string family = py::str(f);
  if (family == Actuation::family) {
    check_keys(d, family, {{"amplitude", "frequency"}, {"phase", "cycles"}});
    Actuation a;
    a.amplitude = get(d, "amplitude", 0.0);
    a.frequency = get(d, "frequency", 0.0);
    a.phase = get(d, "phase", 0.0);
    a.cycles = get(d, "cycles", 1.0);
    return Waveform(a);
  }
  if (family == Harmonics::family) {
    check_keys(d, family, {{"frequency", "amplitudes", "phases"}, {"cycles", "offset"}});
    Harmonics h;
    h.frequency = get(d, "frequency", 0.0);
    h.amplitudes = numbers(d["amplitudes"], "'amplitudes'");
    h.phases = numbers(d["phases"], "'phases'");
    h.cycles = get(d, "cycles", 1.0);
    h.offset = get(d, "offset", 0.0);
    return Waveform(h);
  }
  if (family == PiecewisePolynomial::family) {
    check_keys(d, family, {{"breakpoints", "coefficients"}, {}});
    PiecewisePolynomial p;
    p.breakpoints = numbers(d["breakpoints"], "'breakpoints'");
    const py::object rows = d["coefficients"];
    if (py::isinstance<py::str>(rows) || !(py::isinstance<py::sequence>(rows) || py::isinstance<py::array>(rows)))
      throw py::type_error("waveform 'coefficients': expected a list of rows c[j][i]");
    std::size_t j = 0;
    for (const py::handle row : rows) p.coefficients.push_back(numbers(row, "'coefficients'[" + std::to_string(j++) + "]"));
    return Waveform(p);
  }
  throw InvalidArgument("waveform: unknown family '" + family + "' (use 'sine', 'harmonics' or 'ppoly')");
}

py::dict to_dict(const Waveform& w) {
  // Exactly the keys from_dict reads, so that other tools can read the files.
  py::dict d;
  d["family"] = w.family();
  if (const auto* a = std::get_if<Actuation>(&w.parameters())) {
    d["amplitude"] = a->amplitude;
    d["frequency"] = a->frequency;
    d["phase"] = a->phase;
    d["cycles"] = a->cycles;
  } else if (const auto* h = std::get_if<Harmonics>(&w.parameters())) {
    d["frequency"] = h->frequency;
    d["amplitudes"] = h->amplitudes;
    d["phases"] = h->phases;
    d["cycles"] = h->cycles;
    d["offset"] = h->offset;
  } else {
    const auto& p = std::get<PiecewisePolynomial>(w.parameters());
    d["breakpoints"] = p.breakpoints;
    d["coefficients"] = p.coefficients;
  }
  return d;
}

// x_a's derivative of order 0..3 at every time of `t`, in t's shape.
py::array_t<double> evaluate(const Waveform& w, const py::array_t<double, py::array::c_style | py::array::forcecast>& t,
                             int order) {
  py::array_t<double> out(std::vector<py::ssize_t>(t.shape(), t.shape() + t.ndim()));
  const double* in = t.data();
  double* o = out.mutable_data();
  const py::ssize_t n = t.size();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const Derivatives d = w.at(in[i]);
      o[i] = order == 0 ? d.x : order == 1 ? d.v : order == 2 ? d.a : d.j;
    }
  }
  return out;
}

py::dict run_batch_py(const std::vector<const Waveform*>& waveforms, std::optional<std::vector<RobotParams>> robots,
                      const std::string& method, std::optional<int> threads, std::optional<double> rtol,
                      std::optional<double> atol, py::object progress) {
  // 1. Convert while holding the GIL (the waveforms are copied: Python may drop them meanwhile).
  std::vector<Waveform> waves;
  waves.reserve(waveforms.size());
  for (const Waveform* w : waveforms) waves.push_back(*w);
  const std::vector<RobotParams> rs = robots.value_or(std::vector<RobotParams>{RobotParams{}});
  const SolverOptions solver = solver_options(method, rtol, atol);
  SweepOptions options = sweep_options(threads, progress);
  SweepResult result;
  std::vector<std::int32_t> robot_index, waveform_index;
  // 2. Run the core without the GIL.
  {
    py::gil_scoped_release release;
    result = run_batch(rs, waves, solver, options);
    robot_index.resize(result.size());
    waveform_index.resize(result.size());
    for (std::size_t row = 0; row < result.size(); ++row) {
      robot_index[row] = std::int32_t(row / waves.size());
      waveform_index[row] = std::int32_t(row % waves.size());
    }
  }
  // 3. Build Python objects.
  py::dict out;
  out["robot"] = to_numpy(std::move(robot_index));
  out["waveform"] = to_numpy(std::move(waveform_index));
  add_result_columns(std::move(result), out);
  return out;
}

}  // namespace

void bind_waveform(py::module_& m) {
  py::class_<Waveform>(m, "Waveform", py::dynamic_attr(),
                       "Any actuation x_a(t) on [0, T]: family sine, harmonics or ppoly (use liftoff.Waveform).")
      .def(py::init([](const py::dict& spec) {
             Waveform w = from_dict(spec);
             w.validate();
             return w;
           }),
           py::arg("spec"),
           "A waveform from its dict: {'family': 'sine' | 'harmonics' | 'ppoly', ...} as to_dict writes it.")
      .def("to_dict", &to_dict, "The waveform as a JSON-ready dict, the keys its family's constructor takes.")
      .def_property_readonly("family", &Waveform::family, "'sine', 'harmonics' or 'ppoly'")
      .def_property_readonly("duration", &Waveform::duration, "the time the actuator stops, T [s]")
      .def_property_readonly("n_impulses", &Waveform::n_impulses,
                             "the number of jumps of x_a' (start, stop, breakpoints), each an impulse on the robot")
      .def_property_readonly("pieces", &Waveform::pieces, "the number of pieces (1 without breakpoints)")
      .def("_evaluate", &evaluate, py::arg("t"), py::arg("order"),
           "x_a's derivative of order 0-3 at the times t (an array, any shape).")
      .def(py::pickle([](const Waveform& w) { return to_dict(w); },
                      [](const py::dict& d) {
                        Waveform w = from_dict(d);
                        w.validate();
                        return w;
                      }));

  m.def("_batch", &run_batch_py, py::arg("waveforms"), py::arg("robots") = py::none(), py::arg("method") = "auto",
        py::arg("threads") = py::none(), py::arg("rtol") = py::none(), py::arg("atol") = py::none(),
        py::arg("progress") = py::none(),
        "Runs robots x waveforms (robot slowest) on the thread pool; a dict of numpy columns. Use liftoff.sweep.");
}

}  // namespace liftoff::python
