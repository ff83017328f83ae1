// The registry of the exact method's waveform families. The sine runs on exact_solver.cpp's Case;
// every other family has a Form in exact_wave_<family>.cpp and one entry of Runner below. A family
// added to Waveform::Family without an entry does not compile.

#include "exact/exact_wave.hpp"

#include <limits>
#include <type_traits>
#include <variant>

namespace liftoff::detail::exact {

namespace {

template <class Family>
struct Runner;  // one specialisation per family
template <>
struct Runner<Harmonics> {
  static void run(const Model& M, const SolverOptions& o, JumpResult& out) { run_exact_harmonics(M, o, out); }
  static double peak_com(const Model& M) { return peak_p_def_com_harmonics(M); }
};
template <>
struct Runner<PiecewisePolynomial> {
  static void run(const Model& M, const SolverOptions& o, JumpResult& out) { run_exact_ppoly(M, o, out); }
  static double peak_com(const Model& M) { return peak_p_def_com_ppoly(M); }
};

}  // namespace

// A sine's Model has no wave (Model's constructor takes its closed forms), so the Actuation
// branches below are never taken.

void run_wave(const Model& model, const SolverOptions& options, JumpResult& out) {
  std::visit(
      [&](const auto& f) {
        using Family = std::decay_t<decltype(f)>;
        if constexpr (!std::is_same_v<Family, Actuation>) Runner<Family>::run(model, options, out);
      },
      model.wave->parameters());
}

double peak_p_def_com(const Model& model) {
  return std::visit(
      [&](const auto& f) {
        using Family = std::decay_t<decltype(f)>;
        if constexpr (!std::is_same_v<Family, Actuation>) return Runner<Family>::peak_com(model);
        else return std::numeric_limits<double>::quiet_NaN();
      },
      model.wave->parameters());
}

}  // namespace liftoff::detail::exact
