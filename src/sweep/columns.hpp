#pragma once
// What run_sweep and run_batch share: the result table's memory check and the copy of one case
// into its row.

#include <cstddef>

#include "liftoff/result.hpp"
#include "liftoff/sweep.hpp"

namespace liftoff::detail {

/// Refuses a result table of `count` rows larger than SweepOptions::max_result_bytes (or the
/// available memory), with a message that says how to run it in ranges.
void check_memory(std::size_t count, const SweepOptions& options);
/// Copies one case's summary into row `row` (the solver message is the caller's to keep).
void store_row(const JumpResult& r, std::size_t row, SweepResult& out);

}  // namespace liftoff::detail
