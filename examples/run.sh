#!/usr/bin/env bash
# Runs every example in its small size (--small) into one folder and checks what they wrote; for CI.
#
#   bash examples/run.sh [OUT_DIR]          (default OUT_DIR: build/examples)
#
# Environment:
#   PYTHON  the Python with liftoff installed (default: .venv/bin/python, else python3)
#   BUILD   an existing CMake build of the core, e.g. run.sh's Release build (default: build/cpp);
#           it is installed into build/install, and examples/cpp is built against that
#           installed package in build/examples-cpp.
# Safe to run twice: every step overwrites its outputs (the million-case store is started over
# with --restart, then resumed).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
OUT=$(mkdir -p "${1:-$ROOT/build/examples}" && cd "${1:-$ROOT/build/examples}" && pwd)
BUILD=${BUILD:-$ROOT/build/cpp}
if [[ -z ${PYTHON:-} ]]; then
  if [[ -x $ROOT/.venv/bin/python ]]; then PYTHON=$ROOT/.venv/bin/python; else PYTHON=python3; fi
fi
EX=$ROOT/examples

step() { printf '\n-- examples: %s\n' "$*"; }
fail() { echo "examples/run.sh: FAILED: $*" >&2; exit 1; }
need() { for f in "$@"; do [[ -s $f ]] || fail "missing or empty output $f"; done; }
timed() {  # runs a command, then prints its wall time
  local start=${EPOCHREALTIME//[!0-9]/} us
  "$@"
  us=$((${EPOCHREALTIME//[!0-9]/} - start))
  printf '   (%d.%03d s)\n' $((us / 1000000)) $((us % 1000000 / 1000))
}

step "fig2_map.py --small"
timed "$PYTHON" "$EX/fig2_map.py" --small --out "$OUT"
need "$OUT/fig2_map.png"

step "stiffness_sweep.py --small"
timed "$PYTHON" "$EX/stiffness_sweep.py" --small --out "$OUT"
need "$OUT/stiffness_sweep.csv" "$OUT/stiffness_sweep.png"
rows=$(($(wc -l <"$OUT/stiffness_sweep.csv") - 1))
((rows == 7)) || fail "stiffness_sweep.csv has $rows rows, expected 7 (one per stiffness)"

# The million-case example, small: a fresh run, then one part lost and one truncated (as a kill
# could leave them), then a rerun that must keep the 18 good parts, compute the 2 others and give
# the same summary.
step "million_cases.py --small --restart (a fresh store)"
timed "$PYTHON" "$EX/million_cases.py" --small --restart --out "$OUT" | tee "$OUT/million_cases_run1.log"
grep -q "20 parts, 20 computed, 0 kept" "$OUT/million_cases_run1.log" || fail "million_cases: the fresh run did not compute all 20 parts"
need "$OUT/million_cases_summary.csv" "$OUT/million_cases_summary.md"
cp "$OUT/million_cases_summary.csv" "$OUT/million_cases_summary_run1.csv"
store=$OUT/million_cases.parquet
rm "$store/part-00005.parquet"
truncate -s 100 "$store/part-00012.parquet"
step "million_cases.py --small again, after removing part 5 and truncating part 12: it must resume"
timed "$PYTHON" "$EX/million_cases.py" --small --out "$OUT" | tee "$OUT/million_cases_run2.log"
grep -q "20 parts, 2 computed, 18 kept from an earlier run, 1 incomplete ones redone" "$OUT/million_cases_run2.log" \
  || fail "million_cases: the rerun did not resume (expected 2 parts computed, 18 kept, 1 redone)"
cmp -s "$OUT/million_cases_summary_run1.csv" "$OUT/million_cases_summary.csv" \
  || fail "million_cases: the resumed store's summary differs from the fresh run's"
echo "resumed: 18 parts kept, 2 recomputed, summary identical to the fresh run's"

step "C++: install the core from $BUILD, build examples/cpp against it"
[[ -f $BUILD/CMakeCache.txt ]] || fail "no CMake build in $BUILD (run.sh's build_cpp makes it)"
cmake --build "$BUILD" --target liftoff_core >/dev/null
cmake --install "$BUILD" --prefix "$ROOT/build/install" >/dev/null
cmake -S "$EX/cpp" -B "$ROOT/build/examples-cpp" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$ROOT/build/install" >/dev/null
cmake --build "$ROOT/build/examples-cpp"
step "liftoff_showcase --small"
timed "$ROOT/build/examples-cpp/liftoff_showcase" --small --out "$OUT"
need "$OUT/cpp_showcase.csv" "$OUT/cpp_single_scan.csv"
rows=$(($(wc -l <"$OUT/cpp_showcase.csv") - 1))
((rows == 4)) || fail "cpp_showcase.csv has $rows rows, expected 4 (two jumps x two methods)"

step "all examples ran; outputs in $OUT"
ls -1 "$OUT"
