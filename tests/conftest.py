"""Independent checkers and interpreters of the exporters' outputs (UPPAAL XML, TChecker, DOT).

Written from the formats' documentation, not from the exporters' code, so a wrong export fails:
`check_uppaal(text)`, `parse_tchecker(text)` and `check_dot(text)` raise AssertionError with the
reason. `Interpreter` (TChecker) and `UppaalInterpreter` give the parsed networks their
discrete-time semantics and explore every step (delays, reads, the gadget's moves), so a Büchi
check (`buchi(labels)`) or a UPPAAL query (`query(formula)`) ranges over all runs, not only
those that read. Exposed to tests through the `checks` fixture (tests cannot import each other
here); the `paper` fixture builds the paper's F[c1,c2] green TBA.
"""
from __future__ import annotations

import itertools
import operator
import re
import types
import xml.etree.ElementTree as ET

import pytest

UPPAAL_DOCTYPE = ("<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN' "
                  "'http://www.it.uu.se/research/group/darts/uppaal/flat-1_2.dtd'>")
TOKEN = re.compile(r"\s*(?:(?P<num>\d+(?:\.\d+)?(?:/\d+)?)|(?P<id>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>==|!=|<=|>=|&&|\|\||[-+*/<>=!(),?\[\].]))")
KEYWORDS = {"true", "false", "not", "and", "or", "imply"}


def tokens(text: str) -> list[tuple[str, str]]:
    """(kind, token) pairs of a UPPAAL/TChecker expression; fails on any character it does not know."""
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = TOKEN.match(text, pos)
        assert m and m.end() > pos, f"cannot tokenize {text[pos:]!r} in {text!r}"
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


def _strip_comments(text: str) -> str:
    return "\n".join(line.split("//", 1)[0] for line in text.splitlines())


def uppaal_declarations(text: str) -> dict[str, str]:
    """name -> type ('bool', 'int', 'clock', 'chan', 'const') of a UPPAAL declaration section."""
    names: dict[str, str] = {}
    for stmt in _strip_comments(text).split(";"):
        stmt = stmt.strip()
        if not stmt:
            continue
        m = re.fullmatch(r"(const int|bool|int\[-?\d+,-?\d+\]|clock|chan|broadcast chan)\s+(.+)", stmt, re.S)
        assert m, f"unknown declaration {stmt!r}"
        typ = m.group(1).split("[")[0].replace("broadcast ", "").replace("const int", "const")
        for part in m.group(2).split(","):
            name = part.split("=")[0].strip()
            assert re.fullmatch(r"[A-Za-z_]\w*", name), f"bad identifier {name!r}"
            assert name not in names, f"{name} declared twice"
            if "=" in part:
                init = part.split("=", 1)[1].strip()
                assert re.fullmatch(r"-?\d+|true|false", init), f"initialiser {init!r} is not an integer constant"
            names[name] = typ
    return names


def _atoms(expr: str) -> list[str]:
    return [a.strip() for a in expr.split("&&")]


def check_uppaal(text: str) -> types.SimpleNamespace:
    """Well-formedness of a UPPAAL flat-1.1 document; returns its parsed pieces."""
    head = text.split("\n", 2)
    assert head[0].startswith("<?xml ") and head[1] == UPPAAL_DOCTYPE, "prolog or DOCTYPE wrong"
    root = ET.fromstring(text.encode("utf-8"))
    assert root.tag == "nta"
    order = [c.tag for c in root]
    assert order[0] == "declaration" and order[-2:] == ["system", "queries"], order
    assert set(order[1:-2]) == {"template"}, order
    assert "time scale" in text
    glob = uppaal_declarations(root.find("declaration").text or "")
    assert glob.get("SCALE") == "const"
    ids: dict[str, ET.Element] = {}
    for el in root.iter():
        if "id" in el.attrib:
            assert re.fullmatch(r"id\d+", el.attrib["id"]), el.attrib["id"]
            assert el.attrib["id"] not in ids, f"duplicate id {el.attrib['id']}"
            ids[el.attrib["id"]] = el
    templates = {}
    for t in root.findall("template"):
        tags = [c.tag for c in t]
        expected = ["name"] + (["declaration"] if "declaration" in tags else [])
        assert tags[: len(expected)] == expected, tags
        rest = tags[len(expected):]
        k = rest.index("init")
        assert set(rest[:k]) <= {"location"} and set(rest[k + 1:]) <= {"transition"}, tags
        name = t.find("name").text
        local = uppaal_declarations(t.find("declaration").text or "") if t.find("declaration") is not None else {}
        assert not set(local) & set(glob), f"{name} shadows a global name"
        scope = {**glob, **local}
        locs = {}
        for loc in t.findall("location"):
            ltags = [c.tag for c in loc]
            assert ltags[0] == "name" and ltags == sorted(ltags, key=["name", "label", "urgent", "committed"].index), ltags
            for el in [loc, *loc]:
                if el.tag in ("name", "label", "location"):
                    assert re.fullmatch(r"-?\d+", el.attrib.get("x", "")) and re.fullmatch(r"-?\d+", el.attrib.get("y", "")), f"x/y on {el.tag}"
            locs[loc.attrib["id"]] = loc.find("name").text
            for lab in loc.findall("label"):
                assert lab.attrib["kind"] in ("invariant", "comments"), lab.attrib["kind"]
                if lab.attrib["kind"] == "invariant":
                    for atom in _atoms(lab.text):
                        toks = tokens(atom)
                        assert len(toks) == 3 and scope.get(toks[0][1]) == "clock", f"invariant atom {atom!r}"
                        assert toks[1][1] in ("<", "<="), f"lower bound {atom!r} in an invariant"
                        assert toks[2][0] == "num" and toks[2][1].isdigit(), f"non-integer constant in {atom!r}"
        init = t.find("init").attrib["ref"]
        assert init in locs, f"init ref {init} is not a location of {name}"
        trans = []
        for tr in t.findall("transition"):
            ttags = [c.tag for c in tr]
            assert ttags[:2] == ["source", "target"] and set(ttags[2:]) <= {"label", "nail"}, ttags
            assert ttags[2:] == sorted(ttags[2:], key=["label", "nail"].index), ttags
            src, tgt = tr.find("source").attrib["ref"], tr.find("target").attrib["ref"]
            assert src in locs and tgt in locs, f"transition refs {src}->{tgt} outside {name}"
            labels = {}
            for lab in tr.findall("label"):
                kind = lab.attrib["kind"]
                assert kind in ("guard", "synchronisation", "assignment", "comments"), kind
                assert kind not in labels, f"two {kind} labels"
                assert re.fullmatch(r"-?\d+", lab.attrib["x"]) and re.fullmatch(r"-?\d+", lab.attrib["y"])
                labels[kind] = lab.text
            for nail in tr.findall("nail"):
                assert re.fullmatch(r"-?\d+", nail.attrib["x"]) and re.fullmatch(r"-?\d+", nail.attrib["y"])
            for kind in ("guard", "assignment"):
                for k, tok in tokens(labels.get(kind, "")):
                    if k == "id":
                        assert tok in scope or tok in KEYWORDS, f"undeclared identifier {tok!r} in {kind} of {name}"
                    if k == "num":
                        assert tok.isdigit(), f"non-integer constant {tok!r} in {name}"
            if "synchronisation" in labels:
                m = re.fullmatch(r"([A-Za-z_]\w*)([!?])", labels["synchronisation"])
                assert m and scope.get(m.group(1)) == "chan", labels["synchronisation"]
            for part in (labels.get("assignment") or "").split(","):
                if part.strip():
                    lhs = part.split("=")[0].strip()
                    assert scope.get(lhs) in ("bool", "int", "clock"), f"assignment to {lhs!r}"
                    if scope[lhs] == "clock":
                        assert part.split("=", 1)[1].strip() == "0", f"clock assignment {part!r}"
            trans.append(types.SimpleNamespace(source=locs[src], target=locs[tgt], **{k: labels.get(k) for k in ("guard", "synchronisation", "assignment")}))
        templates[name] = types.SimpleNamespace(name=name, locations=locs, init=locs[init], transitions=trans,
                                                committed={loc.find("name").text for loc in t.findall("location") if loc.find("committed") is not None},
                                                scope=scope)
    system = root.find("system").text.strip()
    m = re.fullmatch(r"system\s+(.+);", system)
    assert m, system
    procs = [p.strip() for p in m.group(1).split(",")]
    assert set(procs) <= set(templates) and len(set(procs)) == len(procs), procs
    queries = []
    for qu in root.find("queries").findall("query"):
        formula, comment = qu.find("formula").text, qu.find("comment").text
        assert comment and len(comment) > 40, "every query says what it means"
        toks = tokens(formula.replace("E<>", "").replace("A[]", ""))
        for k, (kind, tok) in enumerate(toks):
            if kind == "id" and k + 2 < len(toks) and toks[k + 1][1] == ".":
                assert tok in templates and toks[k + 2][1] in templates[tok].locations.values(), f"query names {tok}.{toks[k + 2][1]}"
        queries.append((formula, comment))
    return types.SimpleNamespace(globals=glob, templates=templates, system=procs, queries=queries, root=root)


# -- TChecker -------------------------------------------------------------------------------
TCK_ID = r"[A-Za-z_][A-Za-z0-9_.]*"


def _tck_attrs(text: str, where: str) -> dict[str, str]:
    if not text:
        return {}
    assert text.startswith("{") and text.endswith("}"), f"{where}: attributes {text!r}"
    body = text[1:-1].strip()
    if not body:
        return {}
    parts = body.split(":")
    assert len(parts) % 2 == 0, f"{where}: attributes are key:value pairs separated by ':' ({body!r})"
    out = {}
    for k in range(0, len(parts), 2):
        key, value = parts[k].strip(), parts[k + 1].strip()
        assert re.fullmatch(TCK_ID, key), f"{where}: attribute key {key!r}"
        assert "@" not in value and " " not in value, f"{where}: attribute value {value!r}"
        assert key not in out, f"{where}: attribute {key} twice"
        out[key] = value
    return out


def _tck_expr(expr: str, clocks: set, ints: set, where: str) -> list[tuple[str, str, int]]:
    """A conjunction of atoms `term op int`; clock atoms compare one clock (no diagonals)."""
    atoms = []
    for atom in expr.split("&&"):
        m = re.fullmatch(rf"\s*({TCK_ID})\s*(==|!=|<=|>=|<|>)\s*(-?\d+)\s*", atom)
        assert m, f"{where}: atom {atom!r} is not `variable op integer`"
        name, op, value = m.group(1), m.group(2), int(m.group(3))
        assert name in clocks or name in ints, f"{where}: undeclared {name!r}"
        if name in clocks:
            assert op != "!=" and value >= 0, f"{where}: clock atom {atom!r}"
        atoms.append((name, op, value))
    return atoms


def parse_tchecker(text: str) -> types.SimpleNamespace:
    """Parse a TChecker file by the documented grammar; returns processes, syncs, labels."""
    system = None
    events, clocks, ints, inits, procs = set(), set(), {}, {}, {}
    syncs, comments = [], []
    for n, raw in enumerate(text.splitlines(), 1):
        line, _, comment = raw.partition("#")
        if comment:
            comments.append(comment.strip())
        line = line.strip()
        if not line:
            continue
        where = f"line {n}"
        m = re.fullmatch(r"(\w+):([^{]*)(\{.*\})?", line)
        assert m, f"{where}: not a declaration {line!r}"
        kind, args, attrs_text = m.group(1), m.group(2).split(":"), m.group(3) or ""
        attrs = _tck_attrs(attrs_text, where)
        if system is None:
            assert kind == "system", f"{where}: the system declaration must come first"
        for a in args:
            if kind not in ("int", "sync", "clock"):
                assert re.fullmatch(TCK_ID, a), f"{where}: identifier {a!r}"
        if kind == "system":
            assert system is None and len(args) == 1, f"{where}: second system declaration"
            system = args[0]
        elif kind == "event":
            assert args[0] not in events
            events.add(args[0])
        elif kind == "clock":
            assert len(args) == 2 and args[0] == "1" and args[1] not in clocks | set(ints), f"{where}: clock {args}"
            clocks.add(args[1])
        elif kind == "int":
            size, lo, hi, init, name = args
            assert size == "1" and int(lo) <= int(init) <= int(hi) and name not in ints and name not in clocks, f"{where}: int {args}"
            ints[name] = (int(lo), int(hi))
            inits[name] = int(init)
        elif kind == "process":
            assert args[0] not in procs, f"{where}: process {args[0]} twice"
            procs[args[0]] = types.SimpleNamespace(locations={}, edges=[], initial=[])
        elif kind == "location":
            p, name = args
            assert p in procs and name not in procs[p].locations, f"{where}: location {p}:{name}"
            assert set(attrs) <= {"initial", "committed", "urgent", "labels", "invariant"}, f"{where}: {attrs}"
            inv = _tck_expr(attrs["invariant"], clocks, set(ints), where) if attrs.get("invariant") else []
            for name_, op, _ in inv:
                assert name_ in clocks and op in ("<", "<="), f"{where}: invariant {attrs['invariant']!r} is not an upper bound"
            labels = [lab for lab in attrs.get("labels", "").split(",") if lab]
            procs[p].locations[name] = types.SimpleNamespace(labels=labels, committed="committed" in attrs, invariant=inv)
            if "initial" in attrs:
                assert attrs["initial"] == "", f"{where}: initial takes no value"
                procs[p].initial.append(name)
        elif kind == "edge":
            p, src, tgt, ev = args
            assert p in procs and src in procs[p].locations and tgt in procs[p].locations, f"{where}: edge {args}"
            assert ev in events, f"{where}: undeclared event {ev}"
            assert set(attrs) <= {"provided", "do"}, f"{where}: {attrs}"
            guard = _tck_expr(attrs["provided"], clocks, set(ints), where) if attrs.get("provided") else []
            stmts = []
            for stmt in filter(None, attrs.get("do", "").split(";")):
                m2 = re.fullmatch(rf"({TCK_ID})=(-?\d+|({TCK_ID})\+1)", stmt)
                assert m2, f"{where}: statement {stmt!r}"
                lhs = m2.group(1)
                assert lhs in clocks or lhs in ints, f"{where}: assignment to undeclared {lhs!r}"
                if lhs in clocks:
                    assert m2.group(2) == "0", f"{where}: clock assignment {stmt!r}"
                else:
                    if m2.group(3):
                        assert m2.group(3) in ints
                    else:
                        lo, hi = ints[lhs]
                        assert lo <= int(m2.group(2)) <= hi, f"{where}: {stmt!r} out of the domain"
                stmts.append(stmt)
            procs[p].edges.append(types.SimpleNamespace(source=src, target=tgt, event=ev, guard=guard, do=stmts))
        elif kind == "sync":
            parts = [a.split("@") for a in args]
            assert len(parts) >= 2 and all(len(x) == 2 for x in parts), f"{where}: sync {args}"
            ps = [x[0] for x in parts]
            assert len(set(ps)) == len(ps), f"{where}: a process twice in a sync"
            for p, ev in parts:
                assert p in procs and ev.rstrip("?") in events, f"{where}: sync names {p}@{ev}"
            syncs.append(parts)
        else:
            raise AssertionError(f"{where}: unknown declaration kind {kind!r}")
    assert system is not None, "no system declaration"
    for name, p in procs.items():
        assert p.initial, f"process {name} has no initial location"
    return types.SimpleNamespace(system=system, events=events, clocks=clocks, ints=ints, inits=inits, processes=procs,
                                 syncs=syncs, comments=comments)


# -- interpreters: explicit-state semantics of the exported networks ----------------------------
OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge, "==": operator.eq, "!=": operator.ne}


class Interpreter:
    """Discrete-time semantics of a parsed TChecker network (clocks capped above every constant).

    Time passes in steps of 1/`granularity` scaled time unit (a delay step adds 1 to every clock,
    and every clock constant is multiplied by `granularity`), so the runs explored are the runs
    whose events happen at multiples of that step: exact for WTS-driven networks, a subset of the
    dense-time runs otherwise (a cycle found here is a real run; granularity 2 also reaches the
    open intervals between integers). `explore` follows every step: delays, the gadget's moves,
    steps that read and steps that do not; `buchi(labels)` answers the header's check on that graph.
    """

    def __init__(self, doc, granularity: int = 1):
        self.doc = doc
        self.g = granularity
        self.procs = list(doc.processes)
        self.clocks = sorted(doc.clocks)
        self.ints = sorted(doc.ints)
        consts = [v for p in doc.processes.values() for e in p.edges for name, _, v in e.guard if name in doc.clocks]
        consts += [v for p in doc.processes.values() for loc in p.locations.values() for _, _, v in loc.invariant]
        self.cap = max(consts, default=0) * granularity + 1
        self.synced = {(p, ev) for s in doc.syncs for p, ev in s}

    def labels(self, config) -> set[str]:
        """The labels of the configuration's locations."""
        return {lab for p, q in zip(self.procs, config[0]) for lab in self.doc.processes[p].locations[q].labels}

    def initial(self):
        locs = tuple(self.doc.processes[p].initial[0] for p in self.procs)
        return locs, tuple(self.doc.inits[i] for i in self.ints), tuple(0 for _ in self.clocks)

    def _val(self, config):
        _, ints, clocks = config
        return {**dict(zip(self.ints, ints)), **dict(zip(self.clocks, clocks))}

    def _holds(self, atoms, val) -> bool:
        return all(OPS[op](val[name], v * self.g if name in self.clocks else v) for name, op, v in atoms)

    def _apply(self, stmts, val) -> bool:
        for s in stmts:
            lhs, rhs = s.split("=")
            val[lhs] = val[rhs[:-2]] + 1 if rhs.endswith("+1") else int(rhs)
            if lhs in self.doc.ints:
                lo, hi = self.doc.ints[lhs]
                if not lo <= val[lhs] <= hi:
                    return False
        return True

    def _pack(self, locs, val):
        return tuple(locs), tuple(val[i] for i in self.ints), tuple(min(val[c], self.cap) for c in self.clocks)

    def _inv_ok(self, locs, val) -> bool:
        return all(self._holds(self.doc.processes[p].locations[q].invariant, val) for p, q in zip(self.procs, locs))

    def successors(self, config):
        """(label, successor) pairs: ('sync', event, edges), ('async', process, edge) or ('delay',)."""
        locs, _, _ = config
        val = self._val(config)
        committed = {p for p, q in zip(self.procs, locs) if self.doc.processes[p].locations[q].committed}
        out = []
        steps = []
        for i, p in enumerate(self.procs):
            for e in self.doc.processes[p].edges:
                if e.source == locs[i] and (p, e.event) not in self.synced:
                    steps.append((("async", p, e), [(i, e)]))
        for s in self.doc.syncs:
            options = []
            for p, ev in s:
                i = self.procs.index(p)
                options.append([(i, e) for e in self.doc.processes[p].edges if e.source == locs[i] and e.event == ev])
            for combo in itertools.product(*options):
                steps.append((("sync", s[0][1], combo), list(combo)))
        for label, combo in steps:
            if committed and not any(self.procs[i] in committed for i, _ in combo):
                continue
            if not all(self._holds(e.guard, val) for _, e in combo):
                continue
            new_val, new_locs = dict(val), list(locs)
            if not all(self._apply(e.do, new_val) for _, e in combo):
                continue
            for i, e in combo:
                new_locs[i] = e.target
            if self._inv_ok(new_locs, new_val):
                out.append((label, self._pack(new_locs, new_val)))
        if not committed:
            new_val = {k: (v + 1 if k in self.doc.clocks else v) for k, v in val.items()}
            if self._inv_ok(locs, new_val):
                out.append((("delay",), self._pack(locs, new_val)))
        return out

    def explore(self, limit: int = 200_000):
        """All reachable configurations and the labelled steps between them."""
        start = self.initial()
        seen, stack, steps = {start}, [start], []
        while stack:
            c = stack.pop()
            for label, c2 in self.successors(c):
                steps.append((c, label, c2))
                if c2 not in seen:
                    assert len(seen) < limit, "state space too large for the test"
                    seen.add(c2)
                    stack.append(c2)
        return seen, steps

    def graph(self):
        """The explored configurations as a networkx DiGraph (edge attribute `label`: the step)."""
        import networkx as nx

        seen, steps = self.explore()
        g = nx.DiGraph()
        g.add_nodes_from(seen)
        for c, label, c2 in steps:
            g.add_edge(c, c2, label=label)
        return g

    def buchi(self, labels) -> bool:
        """Is there a reachable cycle visiting every label in `labels` (TChecker's couvscc)?"""
        import networkx as nx

        g = self.graph()
        for comp in nx.strongly_connected_components(g):
            if len(comp) == 1 and not any(g.has_edge(c, c) for c in comp):
                continue
            carried = set().union(*(self.labels(c) for c in comp))
            if set(labels) <= carried:
                return True
        return False


class UppaalInterpreter(Interpreter):
    """Discrete-time semantics of a UPPAAL document (checked by conftest's `check_uppaal`): internal
    edges, binary channels (sender's then receiver's assignments), broadcast channels (every process
    with an enabled receiving edge takes part; all guards read the state before the step), committed
    locations, invariants, unit delays; an assignment leaving a bounded int's range is an error."""

    def __init__(self, doc, granularity: int = 1):
        import re

        self.g = granularity
        self.root = doc.root
        glob = _strip(self.root.find("declaration").text)
        self.broadcast = {n.strip() for m in re.finditer(r"broadcast chan ([^;]+);", glob) for n in m.group(1).split(",")}
        self.ranges = {m.group(3): (int(m.group(1)), int(m.group(2))) for m in re.finditer(r"int\[(-?\d+),(-?\d+)\] (\w+)", glob)}
        self.ranges.update({m.group(1): (0, 1) for m in re.finditer(r"bool (\w+)", glob)})
        self.init_vals = {m.group(1): int(m.group(2)) for m in re.finditer(r"int\[[^\]]*\] (\w+) = (-?\d+)", glob)}
        self.init_vals.update({m.group(1): int(m.group(2) == "true") for m in re.finditer(r"bool (\w+) = (true|false)", glob)})
        self.procs = doc.system
        self.ints = sorted(self.ranges)
        self.tpl = {}
        clocks = []
        for t in self.root.findall("template"):
            name = t.find("name").text
            ids = {loc.attrib["id"]: loc.find("name").text for loc in t.findall("location")}
            locs = {}
            for loc in t.findall("location"):
                inv = next((lab.text for lab in loc.findall("label") if lab.attrib["kind"] == "invariant"), "")
                note = next((lab.text for lab in loc.findall("label") if lab.attrib["kind"] == "comments"), "") or ""
                tags = re.search(r"\[([^\]]*)\]$", note)
                locs[ids[loc.attrib["id"]]] = (self._atoms(inv), loc.find("committed") is not None,
                                               {x.strip() for x in tags.group(1).split(",")} if tags else set())
            edges = []
            for tr in t.findall("transition"):
                lab = {x.attrib["kind"]: x.text for x in tr.findall("label")}
                sync = lab.get("synchronisation")
                edges.append((ids[tr.find("source").attrib["ref"]], ids[tr.find("target").attrib["ref"]],
                              self._atoms(lab.get("guard", "")), (sync[:-1], sync[-1]) if sync else None,
                              [a.strip() for a in (lab.get("assignment") or "").split(",") if a.strip()]))
            decl = t.find("declaration").text or ""
            clocks += [c.strip() for m in re.finditer(r"clock ([^;]+);", _strip(decl)) for c in m.group(1).split(",")]
            self.tpl[name] = (locs, edges, ids[t.find("init").attrib["ref"]])
        self.clocks = sorted(clocks)
        consts = [a[2] for locs, edges, _ in self.tpl.values() for e in edges for a in e[2] if a[0] in self.clocks]
        consts += [a[2] for locs, _, _ in self.tpl.values() for inv, _, _ in locs.values() for a in inv]
        self.cap = max(consts, default=0) * granularity + 1

    def labels(self, config) -> set[str]:
        """The labels a location's comment lists in brackets (the exporters' `[accepting, position]`)."""
        return {lab for p, q in zip(self.procs, config[0]) for lab in self.tpl[p][0][q][2]}

    def query(self, formula: str) -> bool:
        """Evaluate a query the exporters write: `E[] not deadlock`, `A[] not deadlock` or `E<> φ`
        with φ built from `P.loc`, `clock op n`, `true`/`false`, `&&`, `||` and parentheses.
        UPPAAL's meaning: a state is deadlocked when no action step is possible after any delay;
        `E[] not deadlock` asks for an infinite path of action steps (delays in between) that
        never meets a deadlocked state."""
        import re

        import networkx as nx

        g = self.graph()
        action = lambda u, v: g.edges[u, v]["label"][0] != "delay"  # noqa: E731
        delay_only = nx.DiGraph([(u, v) for u, v in g.edges if not action(u, v)])
        delay_only.add_nodes_from(g.nodes)
        acting = {u for u, v in g.edges if action(u, v)}
        live = {c for c in g.nodes if c in acting or nx.descendants(delay_only, c) & acting}
        if formula in ("E[] not deadlock", "A[] not deadlock"):
            if formula.startswith("A"):
                return live == set(g.nodes)
            sub = g.subgraph(live)
            start = self.initial()
            if start not in live:
                return False
            reach = nx.descendants(sub, start) | {start}
            for comp in nx.strongly_connected_components(sub.subgraph(reach)):
                if any(action(u, v) for u in comp for v in sub.successors(u) if v in comp):
                    return True
            return False
        assert formula.startswith("E<> "), formula
        body = formula[4:]
        py = re.sub(r"(\w+)\.(\w+)", lambda mm: f"(locs[{self.procs.index(mm.group(1))}] == {mm.group(2)!r})", body)
        py = re.sub(r"\b([A-Za-z_]\w*) (<=|>=|<|>|==) (\d+)",
                    lambda mm: f"(val[{mm.group(1)!r}] {mm.group(2)} {int(mm.group(3)) * self.g})", py)
        py = py.replace("&&", " and ").replace("||", " or ").replace("false", "False").replace("true", "True")
        return any(eval(py, {}, {"locs": c[0], "val": self._val(c)}) for c in g.nodes)  # noqa: S307

    @staticmethod
    def _atoms(text: str):
        import re

        out = []
        for atom in filter(None, (a.strip() for a in (text or "").split("&&"))):
            m = re.fullmatch(r"(\w+) (==|!=|<=|>=|<|>) (-?\d+)", atom)
            if m:
                out.append((m.group(1), m.group(2), int(m.group(3))))
            elif atom.startswith("!"):
                out.append((atom[1:], "==", 0))
            else:
                assert re.fullmatch(r"\w+", atom), atom
                out.append((atom, "==", 1))
        return out

    def initial(self):
        return (tuple(self.tpl[p][2] for p in self.procs), tuple(self.init_vals.get(i, 0) for i in self.ints),
                tuple(0 for _ in self.clocks))

    def _assign(self, stmts, val) -> bool:
        for a in stmts:
            lhs, rhs = (x.strip() for x in a.split("=", 1))
            rhs = {"true": "1", "false": "0"}.get(rhs, rhs)
            val[lhs] = val[lhs] + 1 if rhs == f"{lhs} + 1" else int(rhs)
            if lhs in self.ranges and not self.ranges[lhs][0] <= val[lhs] <= self.ranges[lhs][1]:
                return False
        return True

    def _inv_ok(self, locs, val) -> bool:
        return all(self._holds(self.tpl[p][0][q][0], val) for p, q in zip(self.procs, locs))

    def successors(self, config):
        locs, _, _ = config
        val = self._val(config)
        committed = {i for i, (p, q) in enumerate(zip(self.procs, locs)) if self.tpl[p][0][q][1]}
        enabled = [[e for e in self.tpl[p][1] if e[0] == locs[i] and self._holds(e[2], val)] for i, p in enumerate(self.procs)]
        steps = []
        for i, es in enumerate(enabled):
            for e in es:
                if e[3] is None:
                    steps.append((("async", self.procs[i], e), [(i, e)]))
                elif e[3][1] == "!" and e[3][0] in self.broadcast:
                    receivers = [[(j, r) for r in enabled[j] if r[3] == (e[3][0], "?")] for j in range(len(self.procs)) if j != i]
                    for combo in itertools.product(*[r for r in receivers if r]):
                        steps.append((("sync", e[3][0], combo), [(i, e), *combo]))
                elif e[3][1] == "!":
                    for j, es2 in enumerate(enabled):
                        for r in es2:
                            if j != i and r[3] == (e[3][0], "?"):
                                steps.append((("sync", e[3][0], (e, r)), [(i, e), (j, r)]))
        out = []
        for label, combo in steps:
            if committed and not any(i in committed for i, _ in combo):
                continue
            new_val, new_locs = dict(val), list(locs)
            if not all(self._assign(e[4], new_val) for _, e in combo):
                continue
            for i, e in combo:
                new_locs[i] = e[1]
            if self._inv_ok(new_locs, new_val):
                out.append((label, self._pack(new_locs, new_val)))
        if not committed:
            new_val = {k: (v + 1 if k in self.clocks else v) for k, v in val.items()}
            if self._inv_ok(locs, new_val):
                out.append((("delay",), self._pack(locs, new_val)))
        return out


def _strip(text: str) -> str:
    return "\n".join(line.split("//", 1)[0] for line in (text or "").splitlines())


# -- DOT --------------------------------------------------------------------------------------
DOT_ID = r'"(?:[^"\\]|\\.)*"'


def check_dot(text: str) -> types.SimpleNamespace:
    """Balanced braces, one digraph, every edge endpoint declared as a node first."""
    depth, in_str, esc = 0, False, False
    for ch in text:
        if in_str:
            esc = (ch == "\\") and not esc
            if ch == '"' and not esc:
                in_str = False
            continue
        if ch == '"':
            in_str = True
        elif ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            assert depth >= 0, "unbalanced braces"
    assert depth == 0 and not in_str, "unbalanced braces or quotes"
    body = [line.strip() for line in text.splitlines() if line.strip() and not line.strip().startswith("//")]
    assert re.fullmatch(rf"digraph {DOT_ID} \{{", body[0]), body[0]
    nodes, edges = {}, []
    for line in body[1:]:
        m = re.fullmatch(rf"({DOT_ID}) -> ({DOT_ID})(?: \[(.*)\])?;", line)
        if m:
            assert m.group(1) in nodes and m.group(2) in nodes, f"edge endpoint not declared: {line}"
            edges.append((m.group(1), m.group(2), m.group(3) or ""))
            continue
        m = re.fullmatch(rf"({DOT_ID}) \[(.*)\];", line)
        if m:
            nodes[m.group(1)] = m.group(2)
    return types.SimpleNamespace(nodes=nodes, edges=edges)


@pytest.fixture
def checks() -> types.SimpleNamespace:
    return types.SimpleNamespace(check_uppaal=check_uppaal, parse_tchecker=parse_tchecker, check_dot=check_dot, tokens=tokens,
                                 Interpreter=Interpreter, UppaalInterpreter=UppaalInterpreter)


# -- objects to export ------------------------------------------------------------------------
def paper_tba(c1, c2, name: str = "F_c1_c2_green"):
    """The paper's TBA for F[c1,c2] green (Example ex:example_1, Fig. fig:TBA_example), edge-labelled.

    The paper labels locations (L(q1) = {green}); in mitlkit's edge-labelled reading an edge
    entering q1 reads green. The guard c < c1 ∨ c > c2 of q0 -> q2 (the figure's; the text says
    c <= c1, which would overlap the q0 -> q1 guard at c = c1) is split into two edges.
    """
    from fractions import Fraction

    from mitlkit.automata.tba import ClockConstraint as C, Edge, TimedBuchiAutomaton

    c1, c2 = Fraction(c1), Fraction(c2)
    return TimedBuchiAutomaton(
        ("q0", "q1", "q2"), {"q0"}, ("c",),
        (Edge("q0", "q0", constraints=(C("c", "<=", c2),)),
         Edge("q0", "q2", constraints=(C("c", "<", c1),), resets={"c"}),
         Edge("q0", "q2", constraints=(C("c", ">", c2),), resets={"c"}),
         Edge("q0", "q1", {"green"}, constraints=(C("c", ">=", c1), C("c", "<=", c2)), resets={"c"}),
         Edge("q1", "q1", resets={"c"}),
         Edge("q2", "q2", resets={"c"})),
        {"green"}, ({"q1"},), name=name)


@pytest.fixture
def paper():
    return paper_tba
