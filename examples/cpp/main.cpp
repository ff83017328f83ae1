// The paper's two showcase jumps from C++, with the installed liftoff core (find_package(liftoff)).
//
// 1. A small sweep with liftoff::run_sweep: phase 3 pi / 2, frequencies from f0 to 2.5 f0 (exact
//    method, on every core), to find the frequency of the best *single* jump.
// 2. liftoff::simulate for the two showcase jumps, each with both methods (CVODE and the closed
//    forms): the *stutter* jump at phi = pi/2, f = 0.72 f0, and that best single jump.
//
// Run:    liftoff_showcase [--out DIR] [--small]       (DIR defaults to out/examples)
// Writes DIR/cpp_single_scan.csv (the sweep, one row per frequency) and DIR/cpp_showcase.csv (one
// row per jump and method). --small, or LIFTOFF_EXAMPLES_SMALL=1, scans 113 frequencies, not 561.
// Build: see CMakeLists.txt next to this file.

#include <liftoff/simulate.hpp>
#include <liftoff/sweep.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr double pi = 3.14159265358979323846;

// One CSV row of a case: its actuation and the results a newcomer looks at first.
void write_case(std::ofstream& csv, const std::string& jump, const char* method, const liftoff::Actuation& act,
                double f0, const liftoff::JumpResult& r) {
  csv << jump << ',' << method << ',' << act.frequency << ',' << act.frequency / f0 << ',' << act.phase / pi << ','
      << r.h_max * 1e3 << ',' << r.h_max / act.amplitude << ',' << liftoff::to_string(r.mode) << ',' << r.n_flights
      << ',' << r.t_liftoff << ',' << r.v_takeoff << ',' << r.flight_time << ',' << r.peak_power << ',' << r.work
      << ',' << liftoff::to_string(r.status) << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out = "out/examples";
  const char* env = std::getenv("LIFTOFF_EXAMPLES_SMALL");
  bool small = env != nullptr && std::string(env) == "1";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (arg == "--small") {
      small = true;
    } else {
      std::cerr << "usage: " << argv[0] << " [--out DIR] [--small]\n";
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  std::cout.precision(4);

  const liftoff::RobotParams robot;  // the paper's robot: m_a = 1.003 kg, m_p = 0.175 kg, k = 5800 N/m, ...
  const double f0 = robot.natural_frequency();

  try {
    // 1. The sweep: phi = 3 pi / 2 at frequencies f0 ... 2.5 f0, A = 4 mm, N = 1 (the Grid's defaults).
    liftoff::Grid grid;
    const int n = small ? 113 : 561;
    for (int i = 0; i < n; ++i) grid.frequency.push_back(f0 * (1.0 + 1.5 * i / (n - 1)));
    grid.phase = {1.5 * pi};
    liftoff::SweepOptions threads;  // threads = 0: every hardware thread
    threads.method = liftoff::Method::exact;
    const liftoff::SweepResult scan = liftoff::run_sweep(grid, robot, {}, threads);

    std::ofstream scan_csv(out / "cpp_single_scan.csv");
    scan_csv.precision(10);
    scan_csv << "frequency,f_over_f0,h_max_mm,mode,n_flights,t_liftoff,peak_power,status\n";
    std::size_t best = 0;
    for (std::size_t i = 0; i < scan.size(); ++i) {  // rows are in grid order: here, by frequency
      scan_csv << grid.frequency[i] << ',' << grid.frequency[i] / f0 << ',' << scan.h_max[i] * 1e3 << ','
               << liftoff::to_string(scan.mode[i]) << ',' << scan.n_flights[i] << ',' << scan.t_liftoff[i] << ','
               << scan.peak_power[i] << ',' << liftoff::to_string(scan.status[i]) << '\n';
      if (scan.h_max[i] > scan.h_max[best]) best = i;
    }
    std::cout << "scan at phi = 3pi/2: " << scan.size() << " frequencies, best " << scan.h_max[best] * 1e3
              << " mm at f/f0 = " << grid.frequency[best] / f0 << "\n";

    // 2. The two showcase jumps, each with both methods.
    struct Jump {
      std::string name;
      double frequency, phase;
    };
    const std::vector<Jump> jumps = {{"stutter (phi = pi/2, f = 0.72 f0)", 0.72 * f0, 0.5 * pi},
                                     {"single (phi = 3pi/2, best f of the scan)", grid.frequency[best], 1.5 * pi}};
    std::ofstream csv(out / "cpp_showcase.csv");
    csv.precision(10);
    csv << "jump,method,frequency,f_over_f0,phase_over_pi,h_max_mm,h_over_A,mode,n_flights,t_liftoff,v_takeoff,"
           "flight_time,peak_power,work,status\n";
    for (const Jump& jump : jumps) {
      liftoff::Actuation act;  // A = 4 mm and N = 1 by default
      act.frequency = jump.frequency;
      act.phase = jump.phase;
      for (liftoff::Method method : {liftoff::Method::cvode, liftoff::Method::exact}) {
        liftoff::SolverOptions options;
        options.method = method;
        const liftoff::JumpResult r = liftoff::simulate(robot, act, options);
        const char* name = method == liftoff::Method::cvode ? "cvode" : "exact";
        write_case(csv, "\"" + jump.name + "\"", name, act, f0, r);
        std::cout << jump.name << ", " << name << ": h = " << r.h_max * 1e3 << " mm (" << r.h_max / act.amplitude
                  << " A), " << liftoff::to_string(r.mode) << ", " << r.n_flights << " flight(s), lift-off at t = "
                  << r.t_liftoff << " s\n";
      }
    }
  } catch (const std::exception& error) {  // liftoff::InvalidArgument, liftoff::SolverError
    std::cerr << "error: " << error.what() << "\n";
    return 1;
  }
  std::cout << "wrote " << (out / "cpp_single_scan.csv").string() << "\nwrote " << (out / "cpp_showcase.csv").string()
            << "\n";
  return 0;
}
