"""Waveforms: any actuation x_a(t) the motor can follow (MODEL.md, "Waveforms").

A Waveform is one of three families, each with its own constructor:

- ``Waveform.sine(amplitude, frequency, phase=0, cycles=1)``: the paper's drive;
- ``Waveform.harmonics(frequency, amplitudes, phases, cycles=1, offset=0)``: up to 32 harmonics;
- ``Waveform.ppoly(breakpoints, coefficients)``: a piecewise polynomial of degree at most 5 in
  ``scipy.interpolate.PPoly``'s layout, and from any PPoly (``from_ppoly``, e.g. a CubicSpline),
  from samples (``from_samples``) or from a function (``from_function``).

Outside ``[0, T]`` the actuator is held at its end positions. Every jump of x_a' (at the start,
the stop, or a breakpoint) is an impulse on the robot; ``n_impulses`` counts them. ``to_dict``
and ``from_dict`` round-trip the JSON file format (the keys each constructor takes).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _core

__all__ = ["Waveform"]

ArrayLike = Union[float, Sequence[float], npt.NDArray[np.float64]]


class Waveform(_core.Waveform):
    """One waveform x_a(t) on [0, T], held at its end values outside; build it with a constructor.

    ``Waveform(spec)`` takes the dict that ``to_dict`` writes. A bad parameter raises ValueError
    naming it (for a piecewise polynomial also the breakpoint and the jump of a discontinuity); a
    wrong type raises TypeError.
    """

    # --- the families ---------------------------------------------------------------------------

    @classmethod
    def sine(cls, amplitude: float, frequency: float, phase: float = 0.0, cycles: float = 1.0) -> "Waveform":
        """The paper's drive, A sin(2 pi f t + phi) for 0 <= t <= N / f: amplitude [m], frequency [Hz], phase [rad]."""
        return cls({"family": "sine", "amplitude": amplitude, "frequency": frequency, "phase": phase,
                    "cycles": cycles})

    @classmethod
    def harmonics(cls, frequency: float, amplitudes: Sequence[float], phases: Sequence[float], cycles: float = 1.0,
                  offset: float = 0.0) -> "Waveform":
        """offset + sum_k A_k sin(2 pi k f t + phi_k), k = 1..K (K <= 32), for 0 <= t <= N / f [m, Hz, rad]."""
        return cls({"family": "harmonics", "frequency": frequency, "amplitudes": list(amplitudes),
                    "phases": list(phases), "cycles": cycles, "offset": offset})

    @classmethod
    def ppoly(cls, breakpoints: Sequence[float], coefficients: Any) -> "Waveform":
        """A piecewise polynomial: ``c[j][i]`` multiplies ``(t - t_i)^(degree - j)`` on ``[t_i, t_i+1]``, ``t_0 = 0``.

        The layout of ``scipy.interpolate.PPoly`` (``c`` of shape (degree + 1, pieces), ``x`` the
        breakpoints), degree at most 5. x_a must be continuous; x_a' may jump (an impulse).
        """
        rows = np.asarray(coefficients, dtype=float)
        if rows.ndim != 2:
            raise ValueError(f"coefficients: shape {rows.shape}: must be 2-d, (degree + 1, pieces)")
        return cls({"family": "ppoly", "breakpoints": list(np.asarray(breakpoints, dtype=float)),
                    "coefficients": rows.tolist()})

    @classmethod
    def from_ppoly(cls, p: Any) -> "Waveform":
        """Any ``scipy.interpolate.PPoly`` (a CubicSpline, an Akima spline, ...) whose first breakpoint is 0."""
        c, x = getattr(p, "c", None), getattr(p, "x", None)
        if c is None or x is None:
            raise TypeError(f"from_ppoly: expected a scipy.interpolate.PPoly, got {type(p).__name__}")
        c = np.asarray(c, dtype=float)
        if c.ndim != 2:
            raise ValueError(f"from_ppoly: coefficients of shape {c.shape}: only scalar-valued PPoly (2-d c) describe x_a")
        return cls.ppoly(np.asarray(x, dtype=float), c)

    @classmethod
    def from_samples(cls, t: Sequence[float], x: Sequence[float], bc_type: Any = "clamped") -> "Waveform":
        """A C2 cubic spline through samples (t [s], x [m]), t[0] = 0; clamped: zero end velocities, no impulse."""
        t = np.asarray(t, dtype=float)
        x = np.asarray(x, dtype=float)
        if t.ndim != 1 or x.shape != t.shape:
            raise ValueError(f"from_samples: t and x must be 1-d of one length, got shapes {t.shape} and {x.shape}")
        if len(t) < 2:
            raise ValueError(f"from_samples: len(t) = {len(t)}: needs at least 2 samples")
        if not np.all(np.isfinite(t)) or not np.all(np.isfinite(x)):
            raise ValueError("from_samples: t and x must be finite")
        if not np.all(np.diff(t) > 0):
            i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise ValueError(f"from_samples: t[{i}] = {float(t[i])!r}: times must be strictly increasing")
        try:
            from scipy.interpolate import CubicSpline  # scipy loads only where a spline is asked for
        except ImportError:
            raise ImportError("Waveform.from_samples needs scipy: pip install 'liftoff[splines]' (or scipy)") from None

        return cls.from_ppoly(CubicSpline(t, x, bc_type=bc_type))

    @classmethod
    def from_function(cls, fn: Callable[[np.ndarray], Any], duration: float, samples: int = 257,
                      bc_type: Any = "clamped") -> "Waveform":
        """``from_samples`` of ``fn(t)`` at `samples` equally spaced times on ``[0, duration]`` (duration in s)."""
        if not (isinstance(samples, (int, np.integer)) and samples >= 2):
            raise ValueError(f"from_function: samples = {samples!r}: must be an integer >= 2")
        if not (np.isfinite(duration) and duration > 0):
            raise ValueError(f"from_function: duration = {duration!r}: must be finite and positive")
        t = np.linspace(0.0, float(duration), int(samples))
        return cls.from_samples(t, np.asarray(fn(t), dtype=float) * np.ones_like(t), bc_type=bc_type)

    # --- files ----------------------------------------------------------------------------------

    @classmethod
    def from_dict(cls, spec: dict) -> "Waveform":
        """The waveform of a dict as ``to_dict`` writes it (the JSON file format)."""
        if not isinstance(spec, dict):
            raise TypeError(f"from_dict: expected a dict, got {type(spec).__name__}")
        return cls(spec)

    @classmethod
    def load(cls, path: Union[str, Path]) -> "Waveform":
        """The waveform in a JSON file written by ``save`` (or by hand in ``to_dict``'s format)."""
        try:
            spec = json.loads(Path(path).read_text())
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: not a waveform file (not JSON: {error})") from None
        if not isinstance(spec, dict):
            raise ValueError(f"{path}: not a waveform file (a JSON {type(spec).__name__}, not an object)")
        return cls(spec)

    def save(self, path: Union[str, Path]) -> None:
        """Writes ``to_dict`` as JSON to `path`."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    # --- values ---------------------------------------------------------------------------------

    def _at(self, t: ArrayLike, order: int) -> Any:
        array = np.asarray(t, dtype=float)
        out = self._evaluate(array, order)
        return float(out) if array.ndim == 0 else out

    def position(self, t: ArrayLike) -> Any:
        """x_a(t) [m] at any times (held at its end values outside [0, T])."""
        return self._at(t, 0)

    def velocity(self, t: ArrayLike) -> Any:
        """x_a'(t) [m/s]: the right limit at a breakpoint, 0 outside [0, T]."""
        return self._at(t, 1)

    def acceleration(self, t: ArrayLike) -> Any:
        """x_a''(t) [m/s^2], impulses left out: the right limit at a breakpoint, 0 outside [0, T]."""
        return self._at(t, 2)

    def jerk(self, t: ArrayLike) -> Any:
        """x_a'''(t) [m/s^3]: the right limit at a breakpoint, 0 outside [0, T]."""
        return self._at(t, 3)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _core.Waveform) and self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]  # mutable-looking: compared by value, not hashed

    def __repr__(self) -> str:
        d = self.to_dict()
        if d["family"] == "sine":
            inner = f"amplitude={d['amplitude']!r}, frequency={d['frequency']!r}, phase={d['phase']!r}, cycles={d['cycles']!r}"
        elif d["family"] == "harmonics":
            inner = f"frequency={d['frequency']!r}, K={len(d['amplitudes'])}, cycles={d['cycles']!r}"
        else:
            inner = f"{self.pieces} pieces, degree {len(d['coefficients']) - 1}, T={self.duration!r}"
        return f"Waveform.{d['family']}({inner})"
