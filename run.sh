#!/usr/bin/env bash
# The project's two commands, each doing its own set-up on a new Debian 12 machine as root:
#   bash run.sh paper   the main job: reproduce the paper's results
#   bash run.sh test    every test: ctest (C++, also sanitized), the examples, the fuzzer, pytest
#                       (Python) and the docs site (mkdocs --strict)
# Both are safe to run twice: installed packages, the venv and the builds are reused.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
ROOT=$PWD
VENV=$ROOT/.venv
APT_PACKAGES=(build-essential cmake ninja-build python3 python3-dev python3-venv
              libsundials-dev libeigen3-dev catch2
              clang libclang-rt-14-dev libomp-14-dev  # clang + libFuzzer; SUNDIALS' CMake wants OpenMP
              chromium)  # the browser tests of liftoff explore (Playwright drives Debian's Chromium)
# playwright is pinned to a version that drives Debian 12's chromium (it cannot download its own browsers here).
PY_PACKAGES=(pybind11 scikit-build-core numpy pandas matplotlib pyarrow tqdm pytest hypothesis scipy
             mkdocs-material "mkdocstrings[python]"  # the docs site
             "dash>=4" playwright==1.65.2             # liftoff explore and its browser tests
             "cma>=4" pymoo                           # liftoff optimize
             "dask[distributed]")                     # sweeps on a Dask cluster (liftoff.distributed)

log() { printf '\n== %s\n' "$*"; }

install_apt() {
  local missing=()
  for p in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    log "apt-get install ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

install_python() {
  if [[ ! -x $VENV/bin/python ]]; then
    log "python venv at $VENV"
    python3 -m venv "$VENV"
  fi
  # Only ask the registry when something is missing: a second run stays offline and fast.
  if ! "$VENV/bin/python" -c "import pybind11, scikit_build_core, numpy, pandas, matplotlib, pyarrow, tqdm, pytest, hypothesis, scipy, mkdocs, mkdocstrings, material, dash, playwright, cma, pymoo, dask, distributed" 2>/dev/null; then
    log "pip install ${PY_PACKAGES[*]}"
    "$VENV/bin/pip" install -q --upgrade pip
    "$VENV/bin/pip" install -q "${PY_PACKAGES[@]}"
  fi
  log "pip install . (the liftoff package and its C++ extension)"
  "$VENV/bin/pip" install -q --no-build-isolation --no-deps "$ROOT"
}

build_cpp() {
  log "cmake build (core, tests, bench)"
  cmake -S "$ROOT" -B "$ROOT/build/cpp" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$ROOT/build/cpp"
}

# The examples (examples/) in their small size into build/examples: the Python ones with the venv's
# python, the C++ one built against the core installed from build/cpp (see examples/run.sh).
examples() {
  log "examples (small) into build/examples"
  PYTHON="$VENV/bin/python" BUILD="$ROOT/build/cpp" bash "$ROOT/examples/run.sh" "$ROOT/build/examples"
}

# The C++ tests again under a sanitizer (address,undefined or thread), in build/<name>.
sanitized_ctest() {
  local name=$1 flags=$2
  log "ctest under -fsanitize=$flags"
  cmake -S "$ROOT" -B "$ROOT/build/$name" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DLIFTOFF_SANITIZE="$flags" -DLIFTOFF_BUILD_BENCH=OFF >/dev/null
  cmake --build "$ROOT/build/$name"
  ctest --test-dir "$ROOT/build/$name" --output-on-failure -j2
}

# The libFuzzer target (fuzz/) under ASan+UBSan for about 60 s; fails on a crash, a sanitizer
# report, a leak or a case running past 10 s. The corpus lives in build/fuzz/corpus (not
# committed), seeded at run time, also with fuzz/regressions/ (inputs that once failed); a
# failing input lands in build/fuzz/artifacts/.
fuzz() {
  local dir=$ROOT/build/fuzz
  log "fuzz: simulate and run_sweep under libFuzzer + address,undefined for 60 s"
  cmake -S "$ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DLIFTOFF_BUILD_FUZZ=ON -DLIFTOFF_SANITIZE=address,undefined -DLIFTOFF_BUILD_TESTS=OFF -DLIFTOFF_BUILD_BENCH=OFF >/dev/null
  cmake --build "$dir" --target fuzz_simulate
  mkdir -p "$dir/corpus" "$dir/artifacts"
  head -c 256 /dev/zero >"$dir/corpus/seed-edges"                  # selector 0: raw zero bits
  printf '\x90%.0s' $(seq 256) >"$dir/corpus/seed-paper"           # selector 0x90: the paper's values
  cp "$ROOT"/fuzz/regressions/* "$dir/corpus/"                       # inputs that once failed
  if ! "$dir/fuzz/fuzz_simulate" -max_total_time=60 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
      -artifact_prefix="$dir/artifacts/" "$dir/corpus" >"$dir/fuzz.log" 2>&1; then
    tail -n 80 "$dir/fuzz.log"
    echo "fuzz: FAILED; the input is in $dir/artifacts/ (replay: $dir/fuzz/fuzz_simulate FILE)" >&2
    return 1
  fi
  grep -E "^Done|stat::number_of_executed_units" "$dir/fuzz.log" || true
}

# The documentation site (mkdocs.yml, docs/) into build/site; --strict fails on any warning,
# including a public Python name without a docstring (docs/hooks/docstrings.py). Not -q: MkDocs
# 1.6's --quiet drops warnings before --strict counts them (mkdocs/mkdocs#4126).
docs() {
  log "mkdocs build --strict (the docs site, into build/site)"
  NO_MKDOCS_2_WARNING=1 "$VENV/bin/mkdocs" build --strict -f "$ROOT/mkdocs.yml"
}

case "${1:-}" in
  paper)
    shift
    install_apt
    install_python
    "$VENV/bin/liftoff" paper --out "$ROOT/out/paper" "$@"
    ;;
  test)
    install_apt
    install_python
    build_cpp
    log "ctest"
    ctest --test-dir "$ROOT/build/cpp" --output-on-failure -j2
    examples
    sanitized_ctest asan address,undefined
    sanitized_ctest tsan thread
    fuzz
    log "pytest"
    "$VENV/bin/python" -m pytest -q "$ROOT/tests/python"
    docs
    ;;
  *)
    echo "usage: bash run.sh {paper|test}" >&2
    exit 2
    ;;
esac
