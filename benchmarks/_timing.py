"""Timing shared by the benchmarks: repeats, median and spread of wall and CPU time, the load.

A benchmark times the code and its baseline in the same process with :func:`timed` and
prints :meth:`Timing.line` for each, then :func:`ratio_line`. On a shared machine the wall
time measures the other processes as much as the code, so the process CPU time (all
threads) is printed beside it and the load average with :func:`load_line`.

A baseline too slow to run at full size is timed at two or more smaller sizes and
extrapolated with :func:`extrapolate` (a model ``a + b n`` or ``a + b n^2`` fitted to the
samples, checked at a size it was not fitted to); its :meth:`Extrapolated.line` says so.
"""

import dataclasses
import os
import time

import numpy as np


@dataclasses.dataclass(frozen=True)
class Timing:
    """Wall and CPU seconds of each repeat of one timed call, and its last result."""

    label: str
    result: object
    wall: np.ndarray
    cpu: np.ndarray

    @property
    def median_wall(self):
        return float(np.median(self.wall))

    @property
    def median_cpu(self):
        return float(np.median(self.cpu))

    def line(self, note=""):
        """``label: wall median [min, max] s, CPU median [min, max] s over n repeats``."""
        return (f"{self.label}: wall {self.median_wall:.3g} s [{self.wall.min():.3g}, {self.wall.max():.3g}], "
                f"CPU {self.median_cpu:.3g} s [{self.cpu.min():.3g}, {self.cpu.max():.3g}] over {self.wall.size} "
                f"repeat{'s' if self.wall.size > 1 else ''}{f' ({note})' if note else ''}")


def timed(label, fn, repeats=3, warmup=0):
    """Call ``fn()`` ``repeats`` times; its wall and process CPU time each time (a :class:`Timing`).

    ``warmup`` untimed calls come first (say, to compile a kernel for the arguments' types).
    """
    for _ in range(warmup):
        fn()
    walls, cpus, result = [], [], None
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        result = fn()
        cpus.append(time.process_time() - c)
        walls.append(time.perf_counter() - w)
    return Timing(label, result, np.array(walls), np.array(cpus))


def ratio_line(new, baseline, scale=1.0):
    """The baseline's median over the new code's, in wall and CPU time.

    ``scale`` multiplies the baseline first, for a baseline run on part of the input and
    extrapolated (say so where it is printed).
    """
    extrapolated = ", baseline extrapolated" if isinstance(baseline, Extrapolated) or scale != 1.0 else ""
    return (f"ratio {baseline.label} / {new.label}: x{scale * baseline.median_wall / new.median_wall:.1f} wall, "
            f"x{scale * baseline.median_cpu / new.median_cpu:.1f} CPU (medians{extrapolated})")


def load_line():
    """``load average 1 min, 5 min on N cores``."""
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


@dataclasses.dataclass(frozen=True)
class Extrapolated:
    """A baseline timed on samples of its input and extrapolated to the full size.

    ``wall`` and ``cpu`` are (low, median, high) at the full size: the median is the
    prediction of the model fitted to the samples' medians; low and high scale it by the
    widest relative spread (min / median, max / median) seen at any sample size. ``basis``
    says from what and by what model, ``check`` how the model did on a size it was not
    fitted to.
    """

    label: str
    wall: np.ndarray
    cpu: np.ndarray
    basis: str
    check: str

    @property
    def median_wall(self):
        return float(self.wall[1])

    @property
    def median_cpu(self):
        return float(self.cpu[1])

    def line(self, note=""):
        """``label: wall median [low, high] s, CPU ... EXTRAPOLATED to ... from ... by ...; check ...``."""
        return (f"{self.label}: wall {self.wall[1]:.3g} s [{self.wall[0]:.3g}, {self.wall[2]:.3g}], "
                f"CPU {self.cpu[1]:.3g} s [{self.cpu[0]:.3g}, {self.cpu[2]:.3g}] EXTRAPOLATED {self.basis}; "
                f"{self.check}{f' ({note})' if note else ''}")


_MODELS = {"linear": (lambda n: n, "a + b n"), "quadratic": (lambda n: n * n, "a + b n^2")}


def extrapolate(label, samples, full, unit, model="linear", check=None):
    """Fit ``t(n) = a + b f(n)`` to timed samples and predict ``t(full)``: an :class:`Extrapolated`.

    Parameters
    ----------
    label : str
    samples : sequence of (float, Timing)
        At least two distinct sizes ``n`` (in ``unit``) and the timing of the baseline at
        each. The model is fitted by least squares to the medians, for wall and for CPU time.
    full : float
        The size to predict.
    unit : str
        What ``n`` counts, e.g. ``"trials"``.
    model : {"linear", "quadratic"}
        ``f(n) = n`` or ``f(n) = n^2``.
    check : (float, Timing), optional
        A size not fitted to, timed: the model's prediction there is printed beside the
        measured medians.
    """
    f, formula = _MODELS[model]
    sizes = np.array([n for n, _ in samples], dtype=float)
    if np.unique(sizes).size < 2:
        raise ValueError(f"extrapolate needs two distinct sample sizes, got {sizes.tolist()}")

    def fit(kind):
        times = [getattr(t, kind) for _, t in samples]
        medians = np.array([np.median(x) for x in times])
        coef = np.polyfit(f(sizes), medians, 1)
        low = min(x.min() / m for x, m in zip(times, medians))
        high = max(x.max() / m for x, m in zip(times, medians))
        predict = lambda n: float(np.polyval(coef, f(float(n))))  # noqa: E731
        return predict, np.array([low, 1.0, high]) * predict(full)

    wall_at, wall = fit("wall")
    cpu_at, cpu = fit("cpu")
    repeats = sorted({t.wall.size for _, t in samples})
    basis = (f"to {full:.4g} {unit} from {', '.join(f'{n:.4g}' for n in sizes)} {unit} "
             f"({'/'.join(map(str, repeats))} repeats each), {model} in {unit}: t = {formula} fitted to the medians")
    if check is None:
        checked = "not checked against a measured size"
    else:
        n, t = check
        pw, pc = wall_at(n), cpu_at(n)
        checked = (f"check at {n:.4g} {unit} (not fitted): predicted CPU {pc:.3g} s, measured {t.median_cpu:.3g} s "
                   f"({100 * (pc / t.median_cpu - 1):+.0f}%); wall {pw:.3g} s vs {t.median_wall:.3g} s "
                   f"({100 * (pw / t.median_wall - 1):+.0f}%)")
    return Extrapolated(label, wall, cpu, basis, checked)
