"""Progress bars: one helper for every phase that can take more than a second.

`progress_bar(desc, total, unit, enabled)` returns a tqdm bar on stderr when `enabled` (None: only
when stderr is a terminal) and a do-nothing bar otherwise, so callers never test for it. With
`enabled=None` a bar only appears once its phase has run for `DELAY` seconds (tqdm's `delay`), so
quick phases print nothing; `enabled=True` (an explicit request) draws at once. A bar shows the phase's name (`desc`) and its counts (`n/total unit`, or `n unit` when the
total is unknown). Use it as a context manager, or call `close()`.

Examples:
    >>> with progress_bar("reachability", total=3, unit="step", enabled=False) as bar:
    ...     for _ in range(3):
    ...         bar.update(1)
    >>> bar.n
    3
"""
from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress_bar", "ProgressBar", "DELAY"]

#: seconds a phase must run before its bar is drawn
DELAY = 1.0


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


def progress_bar(desc: str, total: int | None = None, unit: str = "it", enabled: bool | None = None,
                 leave: bool = False) -> Any:
    """A tqdm bar on stderr named `desc` counting `unit`s (to `total` when known), or a `ProgressBar`.

    `enabled=None` draws only when stderr is a terminal, after `DELAY` seconds; True draws at once
    (e.g. `--progress`, or `progress=True` passed to a search).
    """
    delay = DELAY if enabled is None else 0.0
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return ProgressBar(total)
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=leave, delay=delay, mininterval=0.5,
                dynamic_ncols=True)
