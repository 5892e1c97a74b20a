"""Büchi conditions that mean "accepts a timed word": infinitely many positions, diverging time.

A timed word has infinitely many positions and diverging timestamps. A timed-automata checker's
Büchi check (TChecker: `tck-liveness -l L1,...,Lk`, "a run visiting every listed label infinitely
often") ranges over *all* runs of the exported network, among them runs that stop reading letters
while time passes (the letter process waits forever, an automaton idles in an accepting location)
and Zeno runs (positions ever closer, time converging). Every exported network therefore lists,
beside the automata's acceptance labels, the labels of this module, and the header of a TChecker
file names the complete list (`check_command`):

- `POSITION` (the label "position"), the **position marker**: put by `mark_positions` on committed
  locations of the letter process (the process that chooses the letter of a position and hands it
  to the automata) whose every outgoing edge is the hand-over of the current position (the `read`
  synchronisation, or the WTS's own move when nothing reads). A committed location lets no time
  pass and blocks every non-committed process, so each visit is followed by the hand-over or the
  run is stuck; a run visits a marked location infinitely often iff it has infinitely many
  positions.
- `NONZENO` (the label "nonzeno"), the **time-divergence gadget** (`add_divergence_gadget`): a
  process `Div` with a clock `z` passing the committed location `d1` (label "nonzeno") whenever
  `z >= 1` (one model time unit), resetting `z`. A run visits it infinitely often iff time
  diverges. It is needed where the letter process may space the positions freely (a TBA with its
  free letter process `Env`); a network whose letters come from a WTS has diverging time on every
  run with infinitely many positions (every position is one positive weight after the previous
  one, and there are finitely many weights), so there the gadget is optional.

So the header's check answers exactly: "is some infinite, time-divergent run with infinitely many
positions accepted?". Exporters of new kinds of networks (for instance networks of compiled
components) call `mark_positions` on their letter process and `add_divergence_gadget` when their
letter process can wait arbitrarily, and render the header with `check_command`.

Examples:
    >>> from mitlkit.exporters.ta import Location, Process, TANetwork
    >>> net = TANetwork("n", "time scale 1", 1, liveness_labels=("accepting",))
    >>> env = Process("Env", "set", [Location("set", committed=True), Location("wait")])
    >>> from mitlkit.exporters.ta import EdgeTA
    >>> env.edges.append(EdgeTA("set", "wait", event="read"))
    >>> net.processes.append(env)
    >>> mark_positions(net, env, ["set"], "read")
    >>> check_command(net)
    'tck-liveness -a couvscc -l accepting,position FILE'
"""
from __future__ import annotations

from typing import Iterable

from .ta import ClockAtom, EdgeTA, Location, Process, Reset, TANetwork

POSITION = "position"
NONZENO = "nonzeno"


def _add_label(net: TANetwork, label: str) -> None:
    if label not in net.liveness_labels:
        net.liveness_labels = tuple(net.liveness_labels) + (label,)


def mark_positions(net: TANetwork, proc: Process, locations: Iterable[str], via: str | None) -> None:
    """Label `locations` of the letter process `proc` with `POSITION` and add it to the Büchi list.

    `via`: the event of the edges that hand the position over (`read`; None for a WTS nothing
    reads). Raises ValueError when a location is not committed or has an exit that is not the
    hand-over: visiting it would then not mean a position, and the check would not be exact.
    """
    wanted = set(locations)
    for e in proc.edges:
        if e.source in wanted and e.event != via:  # no exit at all is fine: a dead end, never revisited
            raise ValueError(f"position marker on {proc.name}.{e.source}: every exit must be the hand-over {via}")
    for loc in proc.locations:
        if loc.name in wanted:
            if not loc.committed:
                raise ValueError(f"position marker on {proc.name}.{loc.name}: must be a committed location")
            if POSITION not in loc.labels:
                loc.labels.append(POSITION)
            wanted.discard(loc.name)
    if wanted:
        raise ValueError(f"position marker: {proc.name} has no location {sorted(wanted)[0]}")
    _add_label(net, POSITION)


def declare_empty_sets(net: TANetwork, proc: Process) -> None:
    """Give every Büchi label that no location carries (an empty acceptance set) to a new location
    of `proc` without incoming edges: the tools then know the label, and the check answers no, as
    it must when an acceptance set is empty."""
    carried = {lab for p in net.processes for loc in p.locations for lab in loc.labels}
    names = {loc.name for loc in proc.locations}
    for lab in net.liveness_labels:
        if lab not in carried:
            name, k = f"empty_{lab}", 1
            while name in names:
                name, k = f"empty_{lab}_{k}", k + 1
            names.add(name)
            proc.add(Location(name, labels=[lab], comment="unreachable: this acceptance set has no location"))


def add_divergence_gadget(net: TANetwork, name: str, clock: str, unit: int) -> Process:
    """Append the time-divergence gadget (process `name`, clock `clock`; `unit` = one model time
    unit in the network's scaled constants) and add `NONZENO` to the Büchi list."""
    proc = Process(name, "d0", clocks=[clock],
                   comment="time-divergence gadget: label nonzeno infinitely often <=> time diverges")
    proc.add(Location("d0", grid=(0, 0), comment="a model time unit passes"))
    proc.add(Location("d1", committed=True, labels=[NONZENO], grid=(0, 1)))
    proc.edges.append(EdgeTA("d0", "d1", [ClockAtom(clock, ">=", unit)], None, [Reset(clock)]))
    proc.edges.append(EdgeTA("d1", "d0"))
    net.processes.append(proc)
    _add_label(net, NONZENO)
    return proc


def check_command(net: TANetwork) -> str:
    """The `tck-liveness` call whose answer is the network's Büchi check (generalized: couvscc)."""
    labels = list(net.liveness_labels)
    algo = "ndfs" if len(labels) == 1 else "couvscc"
    return f"tck-liveness -a {algo} -l {','.join(labels)} FILE"


def describe(net: TANetwork) -> list[str]:
    """Header lines saying what the check answers and what each label in its list means."""
    labels = list(net.liveness_labels)
    meaning = {POSITION: "the letter process hands over a position (infinitely often: infinitely many positions)",
               NONZENO: "one more model time unit has passed (infinitely often: time diverges)", **net.label_meanings}
    out = [f"Büchi check: {check_command(net)}",
           "  CYCLE true iff some run visits every one of these labels infinitely often, i.e. iff some infinite "
           "run with infinitely many positions and diverging time is accepted; CYCLE false iff none is"]
    for lab in labels:
        out.append(f"  {lab}: " + meaning.get(lab, "a location of this acceptance set of an automaton"))
    if POSITION in labels and NONZENO not in labels:
        out.append("  time diverges on every run with infinitely many positions: each position comes one positive "
                   "WTS weight after the previous one")
    return out
