"""Progress of long phases: a line when a phase starts and one with its elapsed
time when it ends (stderr), and tqdm bars for step loops -- on a terminal. Where
stderr is a file or a pipe, a bar is plain lines instead (``tivbi: WHAT: 40/100
steps`` at most every :data:`LINE_INTERVAL_S` and at the end): no carriage-return
redraws in a log.

Off by default (library use, tests, study workers); the command line turns it on
(:func:`enable`), as does ``TIVBI_PROGRESS=1``.
"""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager

from tqdm import tqdm

_state = {"on": os.environ.get("TIVBI_PROGRESS") == "1", "depth": 0}

#: seconds between two lines of a bar where stderr is not a terminal
LINE_INTERVAL_S = 10.0


def enable(on: bool = True) -> None:
    """Show (or hide) progress lines and bars from now on."""
    _state["on"] = bool(on)


def enabled() -> bool:
    return _state["on"]


def _line(text: str) -> None:
    tqdm.write(f"tivbi: {'  ' * _state['depth']}{text}", file=sys.stderr)


@contextmanager
def phase(what: str):
    """``with phase("factorising K (23 424 DOF)"):`` -- reports start and elapsed time."""
    if not _state["on"]:
        yield
        return
    _line(f"{what} ...")
    start = time.perf_counter()
    _state["depth"] += 1
    try:
        yield
    finally:
        _state["depth"] -= 1
        _line(f"{what}: {time.perf_counter() - start:.1f} s")


def note(text: str) -> None:
    """One progress line (when progress is on), e.g. what a phase decided."""
    if _state["on"]:
        _line(text)


def _terminal() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty is not None and isatty())


class _Lines:
    """A bar as plain lines (stderr not a terminal): ``update(n)`` adds n items and
    writes ``WHAT: done/total UNITs`` when LINE_INTERVAL_S have passed or all are done."""

    def __init__(self, total: int, what: str, unit: str, initial: int):
        self.total, self.what, self.unit, self.n = total, what, unit, initial
        self._last = time.perf_counter()

    def update(self, n: int = 1) -> None:
        self.n += n
        now = time.perf_counter()
        if self.n >= self.total or now - self._last >= LINE_INTERVAL_S:
            self._last = now
            _line(f"{self.what}: {self.n}/{self.total} {self.unit}s")


@contextmanager
def bar(total: int, what: str, unit: str = "step", initial: int = 0, show: bool | None = None):
    """``with bar(n, "time steps") as b:`` ``b.update(k)`` counts k more of ``total``
    items (``initial`` done before): a tqdm bar on a terminal, plain lines otherwise,
    when progress is on (``show``: on or off for this bar only; default the setting),
    a silent stand-in when off; and a line with the elapsed time at the end."""
    on = _state["on"] if show is None else bool(show)
    start = time.perf_counter()
    if on and not _terminal():
        yield _Lines(total, what, unit, initial)
    else:
        with tqdm(
            total=total,
            initial=initial,
            desc=f"tivbi: {what}",
            unit=unit,
            leave=False,
            file=sys.stderr,
            disable=not on,
            mininterval=0.5,
        ) as b:
            yield b
    if on:
        _line(f"{what}: {time.perf_counter() - start:.1f} s")
