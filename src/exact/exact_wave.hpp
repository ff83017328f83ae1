#pragma once
// The exact method for the waveform families other than the sine: their runners (each in its own file, exact_wave_<family>.cpp, on the generic event
// loop of exact_wave_case.hpp).

#include "liftoff/simulate.hpp"
#include "liftoff/waveform.hpp"
#include "model/model.hpp"

namespace liftoff::detail::exact {

/// One case of a model driven by a general waveform (model.wave set, its family covered).
void run_wave(const Model& model, const SolverOptions& options, JumpResult& out);
/// peak_power of a general waveform (model.wave set, its family covered): the supremum of mu x_a'
/// x_a'' over (0, T), for either method (exact_wave_power.hpp).
double peak_p_def_com(const Model& model);

// The families' runners and peak_power searches.
void run_exact_harmonics(const Model& model, const SolverOptions& options, JumpResult& out);
void run_exact_ppoly(const Model& model, const SolverOptions& options, JumpResult& out);
double peak_p_def_com_harmonics(const Model& model);
double peak_p_def_com_ppoly(const Model& model);

}  // namespace liftoff::detail::exact
