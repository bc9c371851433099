"""Timing shared by the benchmarks: repeats, median and spread of wall and CPU time, the load.

A benchmark times the code and its baseline in the same process with :func:`timed` and
prints :meth:`Timing.line` for each, then :func:`ratio_line`. On a shared machine the wall
time measures the other processes as much as the code, so the process CPU time (all
threads) is printed beside it and the load average with :func:`load_line`.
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


def timed(label, fn, repeats=3):
    """Call ``fn()`` ``repeats`` times; its wall and process CPU time each time (a :class:`Timing`)."""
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
    return (f"ratio {baseline.label} / {new.label}: x{scale * baseline.median_wall / new.median_wall:.1f} wall, "
            f"x{scale * baseline.median_cpu / new.median_cpu:.1f} CPU (medians)")


def load_line():
    """``load average 1 min, 5 min on N cores``."""
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"
