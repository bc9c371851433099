"""Progress of a long command on standard error, readable wherever it goes.

In a terminal, a tqdm bar redrawn in place; redirected to a file, a pipe or a CI log,
one plain line per finished step (no carriage returns, no cursor escapes); disabled, nothing.
"""

import sys
import time

from tqdm import tqdm

__all__ = ["progress_bar", "in_terminal"]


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
