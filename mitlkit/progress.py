"""Progress bars: one helper for every phase that can take more than a second.

`progress_bar(desc, total, unit, enabled)` returns a tqdm bar on stderr, a `LineBar` or a do-nothing
bar, so callers never test for it: False gives nothing; on a terminal a tqdm bar (with
`enabled=None` only once its phase has run for `DELAY` seconds, tqdm's `delay`, so quick phases
print nothing; True, an explicit request, draws at once). When stderr is not a terminal, a command
that called `lines_when_not_a_terminal()` (`mitlkit plan`) gets a `LineBar`: one line when a phase
that ran ≥ `DELAY` s ends (`mitlkit: <desc>: <n>[/<total>] <unit> in <s> s, <rate> <unit>/s`) and
one every `HEARTBEAT` seconds while it runs, so a long run logged to a file never stays silent;
otherwise there `enabled=None` draws nothing and True draws tqdm. A bar shows the phase's name
(`desc`) and its counts (`n/total unit`, or `n unit` when the total is unknown). Use it as a
context manager, or call `close()`.

Examples:
    >>> with progress_bar("reachability", total=3, unit="step", enabled=False) as bar:
    ...     for _ in range(3):
    ...         bar.update(1)
    >>> bar.n
    3
"""
from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from typing import Any, Iterator

__all__ = ["progress_bar", "ProgressBar", "LineBar", "lines_when_not_a_terminal", "DELAY", "HEARTBEAT"]

#: seconds a phase must run before its bar is drawn
DELAY = 1.0
#: seconds between two lines of a running phase when stderr is not a terminal
HEARTBEAT = 30.0
_LINES = [False]


@contextmanager
def lines_when_not_a_terminal(on: bool = True) -> Iterator[None]:
    """Within the block, bars become `LineBar`s when stderr is not a terminal (a command's choice)."""
    before, _LINES[0] = _LINES[0], on
    try:
        yield
    finally:
        _LINES[0] = before


class ProgressBar:
    """The no-op bar: counts like tqdm (`n`, `update`, `close`) but draws nothing."""

    def __init__(self, total: int | None = None):
        self.n = 0
        self.total = total

    def update(self, n: int = 1) -> None:
        self.n += n

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class LineBar(ProgressBar):
    """Progress for a stderr that is not a terminal: one line per phase that ran ≥ `DELAY` s, at its
    end, and one every `HEARTBEAT` s while it runs (counts, elapsed seconds, rate)."""

    def __init__(self, desc: str, total: int | None = None, unit: str = "it"):
        super().__init__(total)
        self.desc, self.unit = desc, unit
        self.start = self.last = time.monotonic()
        self.closed = False

    def line(self, now: float) -> str:
        """The phase's counts so far: `<desc>: <n>[/<total>] <unit> in <s> s[, <rate> <unit>/s]`."""
        secs = now - self.start
        count = f"{self.n}/{self.total}" if self.total is not None else f"{self.n}"
        rate = f", {self.n / secs:.3g} {self.unit}/s" if secs > 0 and self.n else ""
        return f"mitlkit: {self.desc}: {count} {self.unit} in {secs:.1f} s{rate}"

    def _write(self, text: str) -> None:
        sys.stderr.write(text + "\n")
        sys.stderr.flush()

    def update(self, n: int = 1) -> None:
        super().update(n)
        now = time.monotonic()
        if now - self.start >= DELAY and now - self.last >= HEARTBEAT:
            self.last = now
            self._write(self.line(now) + " (running)")

    def close(self) -> None:
        """The phase's one line when it ran at least `DELAY` seconds (once)."""
        now = time.monotonic()
        if not self.closed and now - self.start >= DELAY:
            self._write(self.line(now))
        self.closed = True


def progress_bar(desc: str, total: int | None = None, unit: str = "it", enabled: bool | None = None,
                 leave: bool = False) -> Any:
    """A tqdm bar on stderr named `desc` counting `unit`s (to `total` when known), or a `ProgressBar`.

    `enabled=None` draws only on a terminal, after `DELAY` seconds, or as a `LineBar` (see the module
    doc); True draws at once (e.g. `--progress`).
    """
    if enabled is False:
        return ProgressBar(total)
    delay = DELAY if enabled is None else 0.0
    if not sys.stderr.isatty():
        if _LINES[0]:
            return LineBar(desc, total, unit)
        if enabled is None:
            return ProgressBar(total)
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=leave, delay=delay, mininterval=0.5,
                dynamic_ncols=True)
