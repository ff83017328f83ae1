#pragma once
// Shared pieces of the pybind11 layer: each bind_*.cpp registers one part of liftoff._core.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include "liftoff/simulate.hpp"
#include "liftoff/sweep.hpp"

namespace liftoff::python {

namespace py = pybind11;

/// A substrate as Python sees it (liftoff.Substrate): the core's Substrate and the restitution
/// it sets for the contact, if any (None keeps the robot's e).
struct SubstrateSpec {
  Substrate substrate;      ///< the kind and its parameters
  std::optional<double> e;  ///< the contact's coefficient of restitution [-], or none
};

/// Registers Substrate.
void bind_substrate(py::module_& m);
/// Substrate.__repr__: "Substrate.compliant(m_s=..., k_s=..., zeta_s=...)".
std::string substrate_repr(const SubstrateSpec& spec);
/// `robot` standing on `spec`'s substrate, with its e when it sets one; validated.
RobotParams with_substrate(RobotParams robot, const SubstrateSpec& spec);

/// Registers Robot, simulate, natural_frequency and the result classes.
void bind_core(py::module_& m);
/// Registers _sweep, _min_amplitude and their constants (MODES, STATUSES).
void bind_sweep(py::module_& m);

/// Moves a vector into a numpy array that owns it, without copying the data.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& values) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({owned->size()}, {sizeof(T)}, owned->data(), free_when_done);
}

/// Parses a method name ("cvode", "exact" or "auto"); raises ValueError naming the value otherwise.
Method parse_method(const std::string& name);

/// Moves a SweepResult's columns (h_max ... steps, done), its messages, `cancelled` and `first`
/// into `out` as numpy arrays and Python objects.
void add_result_columns(SweepResult&& result, py::dict& out);

/// SweepOptions for `threads` (None: every hardware thread) whose progress callback takes the GIL,
/// lets a pending Ctrl-C raise, then calls Python's `progress(done, total)` unless it is None.
SweepOptions sweep_options(std::optional<int> threads, py::object progress);

/// Registers Waveform and _batch.
void bind_waveform(py::module_& m);

/// Registers _check_limits and _validate_limits.
void bind_limits(py::module_& m);

/// Builds SolverOptions from Python's optional tolerances; None keeps the defaults.
SolverOptions solver_options(const std::string& method, std::optional<double> rtol, std::optional<double> atol);

}  // namespace liftoff::python
