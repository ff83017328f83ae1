"""bench/bench_heyoka.py: its heyoka model agrees with the exact method, and it exits 2 without heyoka."""

import pathlib
import runpy
import subprocess
import sys

import pytest

import liftoff

BENCH = pathlib.Path(__file__).resolve().parents[2] / "bench" / "bench_heyoka.py"


def test_missing_heyoka_exits_2():
    """With heyoka unimportable the script prints one line and exits with status 2."""
    code = f"import sys; sys.modules['heyoka'] = None; sys.argv = ['bench_heyoka.py']; import runpy; runpy.run_path({str(BENCH)!r}, run_name='__main__')"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "heyoka" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_heyoka_model_matches_exact():
    """h_max, n_flights and t_end of the heyoka model against liftoff's exact method on a few cases."""
    pytest.importorskip("heyoka")
    bench = runpy.run_path(str(BENCH))
    model = bench["HeyokaRigid"](tol=1e-12)
    # A stutter jump, a single jump, one stopped in the air at T (the highest x at T), a multi-jump.
    for f, phi in [(8.0, 1.5), (17.0, 4.7), (6.036036036036036, 4.29350995990605), (2.0, 0.0)]:
        h, n, t_end, status = model.run(f, phi)
        ref = liftoff.simulate(f, phi, method="exact")
        assert status == "ok"
        assert h == pytest.approx(ref.h_max, abs=1e-12)
        assert n == ref.n_flights
        assert t_end == pytest.approx(ref.t_end, abs=1e-9)
