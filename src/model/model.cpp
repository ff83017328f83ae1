#include "model/model.hpp"

#include "exact/exact_wave.hpp"

namespace liftoff::detail {

double Model::peak_p_def_com_wave() const {
  // A branch and bound on the waveform's own closed forms, shared by both methods
  // (exact_wave_power.hpp).
  return exact::peak_p_def_com(*this);
}

}  // namespace liftoff::detail
