#pragma once
// What run_sweep and run_batch share: the result table's memory check and the copy of one case
// into its row.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "liftoff/result.hpp"
#include "liftoff/sweep.hpp"

namespace liftoff::detail {

/// Refuses a result table of `count` rows larger than SweepOptions::max_result_bytes (or the
/// available memory), with a message that says how to run it in ranges.
void check_memory(std::size_t count, const SweepOptions& options);
/// Copies one case's summary into row `row` (the solver message is the caller's to keep).
void store_row(const JumpResult& r, std::size_t row, SweepResult& out);

/// After the workers joined: moves each worker's (index, message) pairs (its `messages`) into
/// out.messages, counts the done rows and records whether the run completed.
template <class Scratch>
void finish_rows(std::vector<Scratch>& workers, bool complete, SweepResult& out) {
  for (auto& worker : workers)
    for (auto& [index, text] : worker.messages) out.messages.emplace(index, std::move(text));
  std::size_t done = 0;
  for (std::uint8_t d : out.done) done += d;
  out.n_done = done;
  out.cancelled = !complete;
}

}  // namespace liftoff::detail
