"""Progress of a long command on standard error, readable wherever it goes.

In a terminal, a tqdm bar redrawn in place; redirected to a file, a pipe or a CI log,
one plain line per finished step (no carriage returns, no cursor escapes); disabled, nothing.
"""

import sys
import time

from tqdm import tqdm

__all__ = ["progress_bar", "in_terminal", "WorkProgress", "format_duration"]


def in_terminal(enabled=True):
    """Whether progress should be drawn as redrawn bars: ``enabled`` and standard error is a terminal."""
    return bool(enabled) and sys.stderr.isatty()


class _Lines:
    """The part of tqdm's interface a report uses, writing one line per :meth:`update`."""

    def __init__(self, total, desc):
        self.total, self.desc, self.done, self.postfix = total, desc, 0, ""
        self.start = time.perf_counter()

    def set_postfix_str(self, text):
        self.postfix = text

    def update(self, n=1):
        self.done += n
        what = f" {self.postfix}" if self.postfix else ""
        print(f"{self.desc}: {self.done}/{self.total}{what} done ({time.perf_counter() - self.start:.1f} s)",
              file=sys.stderr, flush=True)

    def close(self):
        pass


class _Silent(_Lines):
    def update(self, n=1):
        self.done += n


def progress_bar(total, desc, unit, enabled=True):
    """A progress bar over ``total`` steps: tqdm in a terminal, plain lines elsewhere, silent when not ``enabled``."""
    if not enabled:
        return _Silent(total, desc)
    if in_terminal():
        return tqdm(total=total, desc=desc, unit=unit, leave=False)
    return _Lines(total, desc)


def format_duration(seconds):
    """``"42 s"``, ``"3.5 min"`` or ``"1.2 h"``.

    Examples
    --------
    >>> format_duration(42.4), format_duration(210), format_duration(7200)
    ('42 s', '3.5 min', '2.0 h')
    """
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


class WorkProgress:
    """Progress over runs of unequal cost, with an estimate of the time left.

    Each run has a weight (a relative cost, e.g. from
    :func:`gbs_theory.report.protocols.estimate_cost`). When a run finishes,
    :meth:`finished` is told whether it was computed or read back; the estimate is the
    time the computed runs took, scaled by the weight still to come. Runs read back cost
    no time and leave the estimate alone, so a resumed command's estimate is an upper
    bound: runs still to come may be read back too.

    Parameters
    ----------
    weights : sequence of float
        One per run, in the order they will finish.
    desc : str
    enabled : bool
        Draw a bar in a terminal, one line per run elsewhere; nothing when False.
    clock : callable, default time.perf_counter
    """

    def __init__(self, weights, desc, enabled=True, clock=time.perf_counter):
        self.weights = [float(w) for w in weights]
        self.desc, self.enabled, self.clock = desc, bool(enabled), clock
        self.done, self.computed_weight, self.computed_seconds = 0, 0.0, 0.0
        self._bar = tqdm(total=len(self.weights), desc=desc, unit="run", leave=False) \
            if self.enabled and in_terminal() else None
        self._start = self._last = clock()

    def seconds_left(self):
        """The estimated seconds still to come, or None before any computed run."""
        if self.computed_weight <= 0:
            return None
        remaining = sum(self.weights[self.done:])
        return self.computed_seconds * remaining / self.computed_weight

    def finished(self, label, computed=True):
        """Record the end of the next run (``computed`` False when it was read back)."""
        now = self.clock()
        if computed:
            self.computed_seconds += now - self._last
            self.computed_weight += self.weights[self.done]
        self._last = now
        self.done += 1
        left = self.seconds_left()
        eta = "time left unknown" if left is None else f"about {format_duration(left)} left"
        if self._bar is not None:
            self._bar.set_postfix_str(f"{label}; {eta}")
            self._bar.update()
        elif self.enabled:
            share = 100 * sum(self.weights[:self.done]) / max(sum(self.weights), 1e-300)
            print(f"{self.desc}: {self.done}/{len(self.weights)} runs ({share:.0f}% of the work) {label} "
                  f"{'computed' if computed else 'read back'}; {format_duration(now - self._start)} elapsed, {eta}",
                  file=sys.stderr, flush=True)

    def close(self):
        if self._bar is not None:
            self._bar.close()
