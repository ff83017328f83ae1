#include "liftoff/simulate.hpp"

#include <cmath>
#include <memory>
#include <string>

#include "model/check.hpp"
#include "cvode/cvode_solver.hpp"
#include "exact/exact_solver.hpp"
#include "liftoff/error.hpp"
#include "model/model.hpp"
#include "substrate/substrate_solver.hpp"

namespace liftoff {

void SolverOptions::validate() const {
  using namespace detail;
  if (method != Method::cvode && method != Method::exact && method != Method::automatic)
    fail_parameter("method", double(static_cast<int>(method)), "unknown method");
  if (scheme != CvodeScheme::adams_fixed_point && scheme != CvodeScheme::bdf_newton_dense)
    fail_parameter("scheme", double(static_cast<int>(scheme)), "unknown CVODE scheme");
  if (nonstiff != NonstiffScheme::automatic && nonstiff != NonstiffScheme::erk_dormand_prince &&
      nonstiff != NonstiffScheme::cvode_adams)
    fail_parameter("nonstiff", double(static_cast<int>(nonstiff)), "unknown non-stiff scheme");
  require_positive("rtol", rtol);
  if (rtol >= 1.0) fail_parameter("rtol", rtol, "must be below 1");
  require_positive("atol", atol);
  require_positive("time_after_stop", time_after_stop);
  if (max_steps <= 0) fail_parameter("max_steps", double(max_steps), "must be positive");
  if (max_events <= 0) fail_parameter("max_events", double(max_events), "must be positive");
  require_positive("sample_interval", sample_interval);
  if (initial_state) {
    require_finite("initial_state.x", initial_state->x);
    require_finite("initial_state.v", initial_state->v);
  }
}

struct Simulator::Impl {
  SolverOptions options;
  std::unique_ptr<detail::CvodeSolver> cvode;
  std::unique_ptr<detail::ExactSolver> exact;
  std::unique_ptr<detail::SubstrateSolver> substrate;  // made at the first case on a substrate

  // The trajectory length is known in advance: refuse one that could not be stored.
  void check_trajectory(const detail::Model& model) const {
    if (!options.trajectory) return;
    const double rows = (model.T + options.time_after_stop) / options.sample_interval;
    if (!(rows < 1e8))
      detail::fail_parameter("sample_interval", options.sample_interval, "gives more than 1e8 trajectory rows for this case");
  }
  // The method for a case: auto takes the closed forms, which every waveform family has on rigid
  // ground (the sine in exact_solver.cpp, the others in exact_wave.cpp), and CVODE on a
  // substrate, which has none.
  Method resolve(const RobotParams& robot) const {
    if (!robot.substrate.rigid()) {
      if (options.method == Method::exact)
        throw InvalidArgument(std::string("method = exact: the ") + robot.substrate.name() +
                              " substrate has no closed forms; use cvode or auto");
      return Method::cvode;
    }
    return options.method == Method::automatic ? Method::exact : options.method;
  }
  void run(const detail::Model& model, Method method, int n_impulses, JumpResult& out) {
    check_trajectory(model);
    if (model.substrate) {
      if (!substrate) substrate = std::make_unique<detail::SubstrateSolver>(options);
      substrate->run(model, out);
    } else if (method == Method::exact) {
      exact->run(model, out);
    } else {
      if (!cvode) cvode = std::make_unique<detail::CvodeSolver>(options);  // auto's first CVODE case
      cvode->run(model, out);
    }
    out.method = method;
    out.n_impulses = n_impulses;  // the waveform's own count, the same for either method
    out.peak_power = model.peak_p_def_com();  // the actuator's alone: the same for either method
  }
};

Simulator::Simulator(const SolverOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  if (options.method == Method::cvode) impl_->cvode = std::make_unique<detail::CvodeSolver>(options);
  if (options.method != Method::cvode) impl_->exact = std::make_unique<detail::ExactSolver>(options);
}

Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

const SolverOptions& Simulator::options() const { return impl_->options; }

void Simulator::run(const RobotParams& robot, const Actuation& actuation, JumpResult& out) {
  robot.validate();
  actuation.validate();
  const detail::Model model(robot, actuation);
  impl_->run(model, impl_->resolve(robot), model.sine_impulses(), out);
}

void Simulator::run(const RobotParams& robot, const Waveform& waveform, JumpResult& out) {
  robot.validate();
  waveform.validate();
  const detail::Model model(robot, waveform);
  impl_->run(model, impl_->resolve(robot), waveform.n_impulses(), out);
}

JumpResult Simulator::run(const RobotParams& robot, const Waveform& waveform) {
  JumpResult out;
  run(robot, waveform, out);
  return out;
}

JumpResult Simulator::run(const RobotParams& robot, const Actuation& actuation) {
  JumpResult out;
  run(robot, actuation, out);
  return out;
}

JumpResult simulate(const RobotParams& robot, const Actuation& actuation, const SolverOptions& options) {
  Simulator sim(options);
  return sim.run(robot, actuation);
}

JumpResult simulate(const RobotParams& robot, const Waveform& waveform, const SolverOptions& options) {
  Simulator sim(options);
  return sim.run(robot, waveform);
}

}  // namespace liftoff
