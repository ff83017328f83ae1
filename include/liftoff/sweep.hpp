#pragma once
// Sweeps over a grid of cases on a thread pool, and the minimum lift-off amplitude A_min(f).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "liftoff/actuation.hpp"
#include "liftoff/result.hpp"
#include "liftoff/robot.hpp"
#include "liftoff/simulate.hpp"

namespace liftoff {

/// One case of a Grid: which robot and which actuation.
struct GridCase {
  std::size_t robot = 0;  ///< index into Grid::robots (0 when that list is empty)
  Actuation actuation;    ///< amplitude [m], frequency [Hz], phase [rad], cycles [-]
};

/// The outer product of parameter lists. A list of one value is a scalar. Case order, slowest
/// to fastest: robot, cycles, amplitude, frequency, phase; i.e. case index
/// ((((r * n_cycles + c) * n_amplitude + a) * n_frequency + f) * n_phase + p).
struct Grid {
  std::vector<double> frequency;            ///< f [Hz], each > 0; must be given
  std::vector<double> phase = {0.0};        ///< phi [rad], each finite
  std::vector<double> amplitude = {0.004};  ///< A [m], each >= 0
  std::vector<double> cycles = {1.0};       ///< N [-], each > 0
  std::vector<RobotParams> robots;          ///< robots swept; empty: the robot given to run_sweep

  /// Throws InvalidArgument naming the first bad list and index (empty, NaN, inf, out of range),
  /// or a grid whose case count overflows std::size_t.
  void validate() const;
  /// Number of cases, the product of the list sizes (an empty robots list counts as 1).
  std::size_t size() const;
  /// The case at `index` in grid order (index < size()).
  GridCase at(std::size_t index) const;
};

/// Reads a Grid's cases in index order: at(index) after at(index - 1) is an increment of the list
/// indices, where Grid::at divides the index by every list's size (four dependent divisions).
class GridCursor {
 public:
  /// A cursor on `grid`, which must outlive it and stay unchanged while it is used.
  explicit GridCursor(const Grid& grid) : grid_(&grid) {}
  /// The case at `index` (index < grid.size()), in any order; fastest when it follows the last.
  /// The reference stays valid until the next call.
  const GridCase& at(std::size_t index);

 private:
  const Grid* grid_;
  std::size_t next_ = 0;        // the index that follows the last one read
  bool started_ = false;        // a case has been read
  std::size_t phase_ = 0, frequency_ = 0, amplitude_ = 0, cycles_ = 0;  // the lists' indices
  GridCase case_;
};

/// Called with (cases done, cases in the call) from the thread that called the sweep.
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

/// How a sweep is spread over threads, and how it reports and stops.
struct SweepOptions {
  int threads = 0;                       ///< worker threads; 0: every hardware thread; < 0 invalid
  std::optional<Method> method;          ///< overrides SolverOptions::method when set
  std::size_t chunk = 0;                 ///< cases claimed at once by a worker; 0: chosen from the size
  ProgressCallback progress;             ///< optional; called every progress_interval and at the end
  double progress_interval = 0.1;        ///< seconds between progress calls [s], > 0
  const std::atomic<bool>* cancel = nullptr;  ///< optional; when it turns true, workers stop between cases
  std::size_t max_result_bytes = 0;      ///< refuse a larger result table [bytes]; 0: the available memory

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
  /// The number of workers these options give (resolves threads = 0).
  int worker_count() const;
};

/// Result columns of a sweep, one entry per case in grid order, starting at grid index `first`.
struct SweepResult {
  std::size_t first = 0;                 ///< grid index of row 0
  std::vector<double> h_max;             ///< highest x reached [m]
  std::vector<std::int32_t> n_flights;   ///< lift-offs [-]
  std::vector<Mode> mode;                ///< which flight was highest (one byte)
  std::vector<double> t_first_liftoff;   ///< first lift-off time [s]; NaN if none
  std::vector<double> t_liftoff;         ///< lift-off time of the highest flight [s]
  std::vector<double> v_takeoff;         ///< rod velocity at that lift-off [m/s]
  std::vector<double> flight_time;       ///< air time of the highest flight [s]
  std::vector<double> h_tof;             ///< g flight_time^2 / 8 [m]
  std::vector<double> peak_power;        ///< max P_def = mu x_a' x_a'' (centre-of-mass frame) over 0 < t < T [W]
  std::vector<double> peak_power_lab;    ///< the same with lab-frame velocities [W]
  std::vector<double> work;              ///< work on the centre of mass over [0, T] [J]
  std::vector<double> peak_force;        ///< sup |F_m| over 0 < t < T, impulses left out [N]
  std::vector<double> peak_motor_power;  ///< sup P_m = F_m x_a' over 0 < t < T [W]
  std::vector<double> motor_work;        ///< the motor's work, impulses included [J]
  std::vector<double> positive_work;     ///< the motor's positive work, impulses included [J]
  std::vector<double> efficiency;        ///< m g h_max / positive_work [-]
  std::vector<std::int32_t> n_impulses;  ///< jumps of x_a' [-]
  std::vector<double> z_max;             ///< the substrate's deepest point below the original surface [m]
  std::vector<double> substrate_work;    ///< the robot's work on the substrate over [0, T] [J]
  std::vector<double> platform_peak;     ///< a compliant platform's largest displacement [m]; NaN otherwise
  std::vector<double> t_end;             ///< time the case ended [s]
  std::vector<Status> status;            ///< ok or why the case did not finish (one byte)
  std::vector<std::uint32_t> steps;      ///< integrator steps (closed-form evaluations for exact) [-]
  std::vector<std::uint8_t> done;        ///< 1 once the case ran; 0 if a cancel stopped the sweep first
  std::map<std::size_t, std::string> messages;  ///< grid index -> solver message, failed cases only
  std::size_t n_done = 0;                ///< number of rows with done = 1
  bool cancelled = false;                ///< true if the cancel flag stopped the sweep early

  /// Bytes of column storage per case [bytes] (messages not counted).
  static constexpr std::size_t bytes_per_case = 18 * sizeof(double) + 2 * sizeof(std::int32_t) +
                                                sizeof(Mode) + sizeof(Status) + sizeof(std::uint32_t) +
                                                sizeof(std::uint8_t);
  /// Number of rows.
  std::size_t size() const { return h_max.size(); }
  /// Sets the number of rows and marks them not done, keeping capacity; clears messages.
  void reset(std::size_t first_index, std::size_t rows);
};

/// True if both results hold the same rows with bit-identical values (NaNs compare by bits).
bool bitwise_equal(const SweepResult& a, const SweepResult& b);

/// Runs every case of `grid` on `robot` (unless grid.robots is set). Failed cases keep their row
/// with their status; an exception from a case or from the progress callback stops the sweep
/// and is rethrown after every worker has stopped. Throws InvalidArgument for a bad grid,
/// bad options, or a result table larger than the memory limit (then run it in ranges). Like
/// every sweep, batch and min_amplitude, it keeps summaries only: SolverOptions::trajectory is
/// ignored.
SweepResult run_sweep(const Grid& grid, const RobotParams& robot = {}, const SolverOptions& solver = {},
                      const SweepOptions& sweep = {});

/// Runs the cases [first, first + count) of `grid` into `out`, reusing its buffers. Rows are in
/// grid order and out.first = first. Same errors as run_sweep, plus a range past the grid's end.
void run_sweep_range(const Grid& grid, std::size_t first, std::size_t count, SweepResult& out,
                     const RobotParams& robot = {}, const SolverOptions& solver = {},
                     const SweepOptions& sweep = {});

/// Called with each finished range of a chunked sweep; the reference is reused for the next.
using ChunkConsumer = std::function<void(const SweepResult& chunk)>;

/// Runs the whole grid in consecutive ranges of `cases_per_chunk` cases and hands each to
/// `consume` as it finishes, so memory stays bounded by one range. Progress counts cases over
/// the whole grid. Returns false if the cancel flag stopped it (the last chunk handed over is
/// then partial, see SweepResult::done).
bool sweep_chunks(const Grid& grid, std::size_t cases_per_chunk, const ChunkConsumer& consume,
                  const RobotParams& robot = {}, const SolverOptions& solver = {},
                  const SweepOptions& sweep = {});

/// Bisection settings for min_amplitude.
struct MinAmplitudeOptions {
  double resolution = 6.25e-6;   ///< stop once the bracket is narrower than this [m] (the encoder's)
  double amplitude_max = 0.0064; ///< upper end of the search [m]; NaN where it does not lift off
};

/// A_min for each (cycles, phase, frequency), cycles slowest and frequency fastest.
struct MinAmplitudeResult {
  std::vector<double> amplitude_min;  ///< smallest amplitude seen to lift off [m]; NaN: none <= amplitude_max
  std::vector<std::uint8_t> done;     ///< 1 once that bisection finished; 0 if cancelled first
  std::size_t simulations = 0;        ///< number of cases simulated [-]
  bool cancelled = false;             ///< true if the cancel flag stopped it early
};

/// The experiment's bisection on A for each frequency: A = amplitude_max must lift off
/// (n_flights >= 1), then the bracket [0, amplitude_max] halves until narrower than
/// `resolution`; returns its upper end. Runs in parallel over frequencies (progress counts
/// finished frequencies). Throws InvalidArgument for bad input.
std::vector<double> min_amplitude(const std::vector<double>& frequencies, double phase, double cycles,
                                  const RobotParams& robot = {}, const MinAmplitudeOptions& bisection = {},
                                  const SolverOptions& solver = {}, const SweepOptions& sweep = {});

/// min_amplitude over the outer product cycles x phases x frequencies (frequency fastest),
/// in parallel over all of them; reports which are done when cancelled.
MinAmplitudeResult min_amplitude_grid(const std::vector<double>& frequencies, const std::vector<double>& phases,
                                      const std::vector<double>& cycles, const RobotParams& robot = {},
                                      const MinAmplitudeOptions& bisection = {}, const SolverOptions& solver = {},
                                      const SweepOptions& sweep = {});

}  // namespace liftoff
