"""A tool-neutral network of timed automata, rendered by `uppaal.py` and `tchecker.py`.

The builders in `networks.py` encode mitlkit's objects into this model once; the renderers only
spell it. Guards, invariants and updates are lists of atoms (conjunctions; no disjunctions, no
diagonal constraints), constants are integers after scaling (`common.Scale`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence


@dataclass(frozen=True)
class ClockAtom:
    """`clock op bound` with an integer bound."""

    clock: str
    op: str
    bound: int


@dataclass(frozen=True)
class BoolAtom:
    """A proposition variable that must be true (`value`) or false."""

    var: str
    value: bool


@dataclass(frozen=True)
class IntAtom:
    """`var op value` on a bounded integer variable."""

    var: str
    op: str
    value: int


Atom = ClockAtom | BoolAtom | IntAtom


@dataclass(frozen=True)
class Reset:
    clock: str


@dataclass(frozen=True)
class SetBool:
    var: str
    value: bool


@dataclass(frozen=True)
class SetInt:
    var: str
    value: int


Update = Reset | SetBool | SetInt


@dataclass
class Location:
    name: str
    invariant: list[ClockAtom] = field(default_factory=list)
    committed: bool = False
    labels: list[str] = field(default_factory=list)
    comment: str = ""
    grid: tuple[int, int] | None = None  # (row, column) layout hint for drawing tools


@dataclass
class EdgeTA:
    source: str
    target: str
    guard: Sequence[Atom] = field(default_factory=list)  # read only: any list of atoms
    event: str | None = None  # None: asynchronous (TChecker event `tau`)
    updates: Sequence[Update] = field(default_factory=list)
    comment: str = ""


@dataclass
class Process:
    """One automaton; `initial` names its single initial location."""

    name: str
    initial: str
    locations: list[Location] = field(default_factory=list)
    edges: list[EdgeTA] = field(default_factory=list)
    clocks: list[str] = field(default_factory=list)
    comment: str = ""

    def add(self, loc: Location) -> Location:
        self.locations.append(loc)
        return loc


@dataclass(frozen=True)
class Sync:
    """Processes taking an `event` edge together: the first is the sender. `all_of`: every listed
    process must take part (TChecker `sync:`; UPPAAL broadcast, whose completeness the builder
    checks with a counter); otherwise exactly two processes (a binary channel)."""

    event: str
    processes: tuple[str, ...]
    all_of: bool = False


@dataclass(frozen=True)
class BoolVar:
    name: str
    init: bool = False
    comment: str = ""


@dataclass(frozen=True)
class IntVar:
    name: str
    low: int
    high: int
    init: int
    comment: str = ""


@dataclass(frozen=True)
class Query:
    """A UPPAAL query (TChecker has none in the file) and the honest statement of its meaning."""

    formula: str
    comment: str


@dataclass
class TANetwork:
    name: str
    scale_comment: str
    scale: int
    processes: list[Process] = field(default_factory=list)
    variables: list[BoolVar | IntVar] = field(default_factory=list)
    syncs: list[Sync] = field(default_factory=list)
    queries: list[Query] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    liveness_labels: tuple[str, ...] = ()
    tau: str = "tau"
    label_meanings: dict[str, str] = field(default_factory=dict)  # header text of a label, beyond liveness.py's
    divergence_note: str = ""  # header line: why the listed labels mean diverging time, when not by WTS weights

    def events(self) -> list[str]:
        seen: list[str] = []
        for p in self.processes:
            for e in p.edges:
                if e.event is not None and e.event not in seen:
                    seen.append(e.event)
        return seen

    def clocks(self) -> list[str]:
        return [c for p in self.processes for c in p.clocks]
