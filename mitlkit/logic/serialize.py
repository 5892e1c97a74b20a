"""Formulas to and from a JSON tree (`{"op": ..., "interval": ..., "args": [...]}`), iteratively.

Propositions are JSON strings and `true`/`false` JSON booleans. Neither direction recurses, and
`json_text` writes JSON text without the recursion of `json.dumps`, so trees of any depth within
the limits of `mitlkit.logic.limits` round-trip.
"""
from __future__ import annotations

import json
from typing import Any

from ..errors import FormulaError, InputError
from .ast import (
    Always, And, Atom, Const, Eventually, Formula, Iff, Implies, Interval, Next, Not, Or, Release, Temporal, Until,
)
from .limits import MAX_FORMULA_DEPTH, MAX_FORMULA_SIZE, check_limits, depth_error, size_error
from .numbers import fraction_to_json
from .words import to_fraction

__all__ = ["formula_from_json", "formula_to_json", "interval_from_json", "interval_to_json", "json_text"]

_OPS = {Not: "not", And: "and", Or: "or", Implies: "implies", Iff: "iff", Next: "next",
        Eventually: "eventually", Always: "always", Until: "until", Release: "release"}
_CLASSES = {v: k for k, v in _OPS.items()}


def interval_to_json(i: Interval) -> dict:
    return {"lo": fraction_to_json(i.lo), "hi": None if i.hi is None else fraction_to_json(i.hi),
            "lo_closed": i.lo_closed, "hi_closed": i.hi_closed}


def interval_from_json(obj: Any, where: str) -> Interval:
    """An `Interval` from `{"lo": .., "hi": .., "lo_closed": .., "hi_closed": ..}`; `InputError` at `where`."""
    if not isinstance(obj, dict):
        raise InputError(where, "expected an interval object")
    unknown = sorted(set(obj) - {"lo", "hi", "lo_closed", "hi_closed"})
    if unknown:
        raise InputError(f"{where}.{unknown[0]}", "unknown key (allowed: lo, hi, lo_closed, hi_closed)")
    if "lo" not in obj:
        raise InputError(f"{where}.lo", "missing")
    for key in ("lo_closed", "hi_closed"):
        if key in obj and not isinstance(obj[key], bool):
            raise InputError(f"{where}.{key}", f"expected true or false, got {obj[key]!r}")
    hi = obj.get("hi")
    try:
        return Interval(to_fraction(obj["lo"], f"{where}.lo"), None if hi is None else to_fraction(hi, f"{where}.hi"),
                        obj.get("lo_closed", True), obj.get("hi_closed", False))
    except FormulaError as e:
        raise InputError(where, str(e)) from None


def formula_to_json(f: Formula) -> Any:
    """The JSON tree of `f` (nested dicts and lists; shared subformulas appear at each use)."""
    done: dict[Formula, Any] = {}
    for g in f.subformulas():
        if isinstance(g, Const):
            done[g] = g.value
        elif isinstance(g, Atom):
            done[g] = g.name
        else:
            node: dict[str, Any] = {"op": _OPS[type(g)], "args": [done[c] for c in g.children()]}
            if isinstance(g, Temporal):
                node["interval"] = interval_to_json(g.interval)
            done[g] = node
    return done[f]


def formula_from_json(obj: Any, where: str = "formula") -> Formula:
    """The formula of a JSON tree, checked against `mitlkit.logic.limits`.

    Raises `InputError` naming the node (`formula.args[1].interval.lo`) on anything malformed,
    and on a tree past `MAX_FORMULA_SIZE` or `MAX_FORMULA_DEPTH` before building it.
    """
    # frames: [json node, parent frame, index in the parent, depth, built children]
    frames: list[list] = [[obj, None, 0, 0, []]]
    stack: list[tuple[int, bool]] = [(0, False)]

    def path(frame: int) -> str:
        parts = []
        while frames[frame][1] is not None:
            parts.append(f".args[{frames[frame][2]}]")
            frame = frames[frame][1]
        return where + "".join(reversed(parts))

    root: Formula | None = None
    while stack:
        frame, ready = stack.pop()
        node, parent, _k, depth, built = frames[frame]
        if ready:
            f = _build(node, built, frame, path)
            frames[frame][4] = None
            if parent is None:
                root = f
            else:
                frames[parent][4].append(f)
            continue
        args = _shape(node, frame, path)
        if args and depth + 1 > MAX_FORMULA_DEPTH:
            raise InputError(path(frame), depth_error(depth + 1))
        if len(frames) + len(args) > MAX_FORMULA_SIZE:
            raise InputError(where, size_error(len(frames) + len(args)))
        stack.append((frame, True))
        for k in range(len(args) - 1, -1, -1):
            frames.append([args[k], frame, k, depth + 1, []])
            stack.append((len(frames) - 1, False))
    assert root is not None  # the root frame is the last one finished
    return check_limits(root, where)


def _shape(node: Any, frame: int, path) -> list:
    """The arguments of an operator node, after checking its keys and arity (leaves: none)."""
    if isinstance(node, (bool, str)):
        return []
    if not isinstance(node, dict) or not isinstance(node.get("op"), str) or node["op"] not in _CLASSES:
        raise InputError(path(frame), f"expected a proposition, a boolean or an operator node ({', '.join(_CLASSES)})")
    cls = _CLASSES[node["op"]]
    allowed = {"op", "args", "interval"} if issubclass(cls, Temporal) else {"op", "args"}
    unknown = sorted(set(node) - allowed)
    if unknown:
        raise InputError(f"{path(frame)}.{unknown[0]}", f"unknown key for {node['op']} (allowed: {', '.join(sorted(allowed))})")
    args = node.get("args", [])
    if not isinstance(args, list) or len(args) != len(cls._fields):
        raise InputError(f"{path(frame)}.args", f"{node['op']} takes a list of {len(cls._fields)} argument(s)")
    return args


def _build(node: Any, children: list[Formula], frame: int, path) -> Formula:
    if isinstance(node, bool):
        return Const(node)
    if isinstance(node, str):
        try:
            return Atom(node)
        except FormulaError as e:
            raise InputError(path(frame), str(e)) from None
    cls = _CLASSES[node["op"]]
    if issubclass(cls, Temporal):
        try:  # the path is spelled out only for an error (building it for every node is quadratic)
            interval = interval_from_json(node.get("interval", {"lo": 0}), ".interval")
        except InputError as e:
            raise InputError(path(frame) + e.where, e.message) from None
        return cls(*children, interval)
    return cls(*children)


class _Text(str):
    """A piece of finished JSON text on the writer's stack (as opposed to a value still to write)."""


def json_text(obj: Any, indent: int | None = None) -> str:
    """`json.dumps(obj, indent=indent)` for dicts (str keys), lists, tuples and scalars, without recursion.

    Examples
    --------
    >>> json_text({"op": "not", "args": ["p"]})
    '{"op": "not", "args": ["p"]}'
    """
    out: list[str] = []
    stack: list[tuple[Any, int]] = [(obj, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, _Text):
            out.append(item)
            continue
        if isinstance(item, dict) and item:
            entries: list[tuple[_Text | None, Any]] = [(_Text(json.dumps(k) + ": "), v) for k, v in _str_keys(item)]
        elif isinstance(item, (list, tuple)) and item:
            entries = [(None, v) for v in item]
        else:
            out.append(json.dumps(item))
            continue
        opening, closing = ("{", "}") if isinstance(item, dict) else ("[", "]")
        if indent is None:
            first, sep, last = _Text(opening), _Text(", "), _Text(closing)
        else:
            pad = "\n" + " " * (indent * (level + 1))
            first, sep, last = _Text(opening + pad), _Text("," + pad), _Text("\n" + " " * (indent * level) + closing)
        pieces: list[tuple[Any, int]] = [(first, 0)]
        for k, (key, value) in enumerate(entries):
            if k:
                pieces.append((sep, 0))
            if key is not None:
                pieces.append((key, 0))
            pieces.append((value, level + 1))
        pieces.append((last, 0))
        stack.extend(reversed(pieces))
    return "".join(out)


def _str_keys(d: dict):
    for k, v in d.items():
        if not isinstance(k, str):
            raise TypeError(f"json_text writes str keys only, got {k!r}")
        yield k, v
