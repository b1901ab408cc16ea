#!/usr/bin/env python3
"""Cross-check tlc's DFAs against ltlf2dfa (with MONA) on random co-safe formulas.

Run through ../crosscheck-ltlf2dfa, which installs MONA and ltlf2dfa and builds tlc; this file
needs the venv's Python (it imports ltlf2dfa). See README.md beside it for what is compared and
how each tool's conventions are accounted for.

Exit status: 0 when every formula agrees (language-equivalent on non-empty words, same number of
states after the accounting, tlc's DFA deterministic, complete and trap-flagged as specified);
1 on any disagreement or failure of either tool; 2 on bad usage.
"""

import argparse
import collections
import json
import os
import random
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections import deque

SEED = 20240611
DEFAULT_COUNT = 250
ATOM_POOL = "abcde"
MAX_NODES = 25
# With --atoms LO-HI: formulas over exactly k atoms, k ~ U{LO..HI}, from this pool, of 2k to
# 2k + WIDE_EXTRA_NODES nodes.
WIDE_POOL = "abcdefghijklmnop"
WIDE_EXTRA_NODES = 12

# ---------------------------------------------------------------------------------------------
# Formula generator
#
# A formula is a tuple: ("atom", name) | ("not", name) | ("F", f) | ("X", f) | ("U", f, g) |
# ("&", f, g) | ("|", f, g). Size counts every operator and every atom occurrence, so `!a` is 2
# nodes and `F (a U !b)` is 5.


def gen_formula(rng, size, atoms):
    """A random formula of exactly `size` nodes over `atoms` (negation on atoms only)."""
    if size == 1:
        return ("atom", rng.choice(atoms))
    if size == 2:
        kind = rng.choice(["not", "F", "X"])
        if kind == "not":
            return ("not", rng.choice(atoms))
        return (kind, ("atom", rng.choice(atoms)))
    kind = rng.choice(["F", "X", "U", "&", "|", "U", "&", "|"])
    if kind in ("F", "X"):
        return (kind, gen_formula(rng, size - 1, atoms))
    left = rng.randint(1, size - 2)
    return (kind, gen_formula(rng, left, atoms), gen_formula(rng, size - 1 - left, atoms))


def formula_atoms(f, acc=None):
    acc = set() if acc is None else acc
    if f[0] in ("atom", "not"):
        acc.add(f[1])
    else:
        for sub in f[1:]:
            formula_atoms(sub, acc)
    return acc


def holds(f, word, t=0):
    """SPEC section 2 (Boolean column) straight from the table: word is a non-empty list of
    {atom: bool}, t a position in it."""
    k, n = f[0], len(word)
    if k == "atom":
        return word[t].get(f[1], False)
    if k == "not":
        return not word[t].get(f[1], False)
    if k == "&":
        return holds(f[1], word, t) and holds(f[2], word, t)
    if k == "|":
        return holds(f[1], word, t) or holds(f[2], word, t)
    if k == "X":
        return t + 1 < n and holds(f[1], word, t + 1)
    if k == "F":
        return any(holds(f[1], word, u) for u in range(t, n))
    if k == "U":
        for u in range(t, n):
            if holds(f[2], word, u):
                return True
            if not holds(f[1], word, u):
                return False
        return False
    raise ValueError(k)


def count_leaves(f):
    if f[0] in ("atom", "not"):
        return 1
    return sum(count_leaves(sub) for sub in f[1:])


def formula_size(f):
    if f[0] == "atom":
        return 1
    if f[0] == "not":
        return 2
    return 1 + sum(formula_size(sub) for sub in f[1:])


def to_text(f, top=True):
    """Print with a parenthesis around every binary subformula (except at the top), so that the
    two tools' precedence and associativity rules never matter. The same text goes to both."""
    k = f[0]
    if k == "atom":
        return f[1]
    if k == "not":
        return "!" + f[1]
    if k in ("F", "X"):
        return f"{k} {to_text(f[1], top=False)}"
    text = f"{to_text(f[1], top=False)} {k} {to_text(f[2], top=False)}"
    return text if top else f"({text})"


def generate(seed, count, atom_range=None):
    """`count` distinct formulas: k ~ U{1..5} atoms (the first k of a..e, each occurring, unless
    the formula has fewer than k leaves), size ~ U{1..25} nodes, the shape drawn top-down. With
    `atom_range` (lo, hi): k ~ U{lo..hi} atoms of WIDE_POOL, every one occurring, size ~
    U{2k..2k + WIDE_EXTRA_NODES} (a shape with fewer than k leaves is drawn again)."""
    rng = random.Random(seed)
    seen, out = set(), []
    tries = 0
    while len(out) < count:
        tries += 1
        if tries > 100 * count:
            raise RuntimeError("generator could not find enough distinct formulas")
        if atom_range:
            k = rng.randint(*atom_range)
            f = gen_formula(rng, rng.randint(2 * k, 2 * k + WIDE_EXTRA_NODES), list(WIDE_POOL[:k]))
            if count_leaves(f) < k:
                continue
            # every one of the k atoms at some leaf, the other leaves drawn at random
            names = list(WIDE_POOL[:k]) + [rng.choice(WIDE_POOL[:k]) for _ in range(count_leaves(f) - k)]
            rng.shuffle(names)
            f = relabel(f, iter(names))
        else:
            k = rng.randint(1, len(ATOM_POOL))
            size = rng.randint(1, MAX_NODES)
            while True:  # all k atoms occur, unless the formula has fewer leaves
                f = gen_formula(rng, size, list(ATOM_POOL[:k]))
                if len(formula_atoms(f)) == min(k, count_leaves(f)):
                    break
        text = to_text(f)
        if text in seen:
            continue
        seen.add(text)
        out.append((text, sorted(formula_atoms(f)), formula_size(f), f))
    return out


def relabel(f, names):
    """`f` with its leaves' atoms taken in order from the iterator `names`."""
    if f[0] in ("atom", "not"):
        return (f[0], next(names))
    return (f[0],) + tuple(relabel(sub, names) for sub in f[1:])


def parse_formula(text):
    """The generator's language back from text (for --formula): `|` < `&` < `U` (right) < the
    unary `! F X`; `!` on atoms only; `true`/`false` are not supported."""
    toks = re.findall(r"[a-z][a-z0-9_]*|[()!&|UFX]|\S", text)
    pos = [0]

    def peek():
        return toks[pos[0]] if pos[0] < len(toks) else None

    def take():
        pos[0] += 1
        return toks[pos[0] - 1]

    def disj():
        f = conj()
        while peek() == "|":
            take()
            f = ("|", f, conj())
        return f

    def conj():
        f = until()
        while peek() == "&":
            take()
            f = ("&", f, until())
        return f

    def until():
        f = unary()
        if peek() == "U":
            take()
            return ("U", f, until())
        return f

    def unary():
        tok = take()
        if tok in ("F", "X"):
            return (tok, unary())
        if tok == "!":
            a = take()
            if not re.fullmatch(r"[a-z][a-z0-9_]*", a):
                raise ValueError(f"`!` must stand on an atom in {text!r}")
            return ("not", a)
        if tok == "(":
            f = disj()
            if take() != ")":
                raise ValueError(f"missing `)` in {text!r}")
            return f
        if re.fullmatch(r"[a-z][a-z0-9_]*", tok or ""):
            return ("atom", tok)
        raise ValueError(f"unexpected {tok!r} in {text!r}")

    f = disj()
    if peek() is not None:
        raise ValueError(f"trailing {peek()!r} in {text!r}")
    return f


def random_words(rng, atoms, count, max_len=8):
    """`count` non-empty words: every word of length 1 (if there are at most `count`), every word
    of length 2 if those take at most half of `count`, and random words of random length
    1..max_len for the rest."""
    nl = 1 << len(atoms)
    words = [[x] for x in range(nl)] if nl <= count else []
    if nl + nl * nl <= count // 2:
        words += [[x, y] for x in range(nl) for y in range(nl)]
    words = words[:count]
    while len(words) < count:
        words.append([rng.randrange(nl) for _ in range(rng.randint(1, max_len))])
    return words


def atom_masks(atoms):
    """Bit-parallel letter sets: for each atom, the int whose bit `letter` is set where the atom
    holds in that letter (2^len(atoms) bits), and the mask of every letter."""
    nl = 1 << len(atoms)
    full = (1 << nl) - 1
    masks = {}
    for i, a in enumerate(atoms):
        block = (1 << (1 << i)) - 1  # 2^i ones: the letters below 2^i, where atom i is false
        period = 1 << (i + 1)
        pattern = block << (1 << i)  # then 2^i letters where it holds
        m = 0
        for start in range(0, nl, period):
            m |= pattern << start
        masks[a] = m
    return masks, full


def mask_letters(mask):
    """The letters (bit positions) set in `mask`, in increasing order."""
    bits = bin(mask)[:1:-1]
    return [i for i, c in enumerate(bits) if c == "1"]


def word_valuations(atoms, word):
    return [{a: bool(x >> i & 1) for i, a in enumerate(atoms)} for x in word]


# ---------------------------------------------------------------------------------------------
# Explicit DFAs
#
# A DFA over the letters of `atoms` (a sorted list of names): a letter is an int whose bit i says
# whether atoms[i] holds. delta[q][letter] is the successor, or None where the automaton has no
# transition (completed later with a sink).


class DFA:
    def __init__(self, atoms, n, initial, accepting, delta, labels=None, names=None):
        self.atoms = atoms
        self.names = names  # the tool's own state numbers, for printing
        self.n = n
        self.initial = initial
        self.accepting = set(accepting)
        self.delta = delta
        self.labels = labels or {}  # (src, dst) -> [guard text of each edge], for printing

    @property
    def letters(self):
        return 1 << len(self.atoms)

    def is_complete(self):
        return all(t is not None for row in self.delta for t in row)

    def completed(self):
        """The same DFA with a fresh rejecting sink for missing transitions (if any)."""
        if self.is_complete():
            return self
        sink = self.n
        delta = [[sink if t is None else t for t in row] for row in self.delta]
        delta.append([sink] * self.letters)
        names = self.names + ["(sink)"] if self.names else None
        return DFA(self.atoms, self.n + 1, self.initial, self.accepting, delta, self.labels, names)

    def with_initial_verdict(self, accept_empty):
        """The DFA of (L minus the empty word), or (L plus the empty word): a fresh initial state
        that copies the old initial state's outgoing transitions, accepting iff `accept_empty`.
        The old initial state stays (it may be reached again); `reachable()` drops it if not."""
        fresh = self.n
        delta = [list(row) for row in self.delta] + [list(self.delta[self.initial])]
        acc = set(self.accepting)
        if accept_empty:
            acc.add(fresh)
        return DFA(self.atoms, self.n + 1, fresh, acc, delta, self.labels)

    def reachable(self):
        """Restricted to the states reachable from the initial state, renumbered BFS-wise."""
        order, index = [self.initial], {self.initial: 0}
        queue = deque([self.initial])
        while queue:
            q = queue.popleft()
            for t in self.delta[q]:
                if t is not None and t not in index:
                    index[t] = len(order)
                    order.append(t)
                    queue.append(t)
        delta = [[None if t is None else index[t] for t in self.delta[q]] for q in order]
        acc = {index[q] for q in order if q in self.accepting}
        return DFA(self.atoms, len(order), 0, acc, delta)

    def minimised(self):
        """Moore's partition refinement on the complete, reachable DFA."""
        d = self.completed().reachable()
        block = [1 if q in d.accepting else 0 for q in range(d.n)]
        while True:
            sig = {}
            new = []
            for q in range(d.n):
                key = (block[q], tuple(block[t] for t in d.delta[q]))
                new.append(sig.setdefault(key, len(sig)))
            if len(sig) == len(set(block)):
                block = new
                break
            block = new
        nb = len(set(block))
        delta = [None] * nb
        acc = set()
        for q in range(d.n):
            b = block[q]
            if delta[b] is None:
                delta[b] = [block[t] for t in d.delta[q]]
            if q in d.accepting:
                acc.add(b)
        return DFA(d.atoms, nb, block[d.initial], acc, delta).reachable()

    def dead_states(self):
        """Non-accepting states from which no accepting state is reachable."""
        live = set(self.accepting)
        changed = True
        while changed:
            changed = False
            for q in range(self.n):
                if q not in live and any(t in live for t in self.delta[q] if t is not None):
                    live.add(q)
                    changed = True
        return {q for q in range(self.n) if q not in live}


def word_text(atoms, word):
    return " ".join(letter_text(atoms, x) for x in word)


def letter_text(atoms, letter):
    if not atoms:
        return "{}"
    return "{" + ", ".join(a if letter >> i & 1 else "!" + a for i, a in enumerate(atoms)) + "}"


def dump(dfa, title, flags=None):
    """The automaton as read, with the tool's own guard texts and state numbers."""
    name = (lambda q: dfa.names[q]) if dfa.names else (lambda q: q)
    lines = [f"  {title}: {dfa.n} states, initial {name(dfa.initial)}, atoms {dfa.atoms}"]
    for q in range(dfa.n):
        tags = []
        if q in dfa.accepting:
            tags.append("accepting")
        if flags and q in flags:
            tags.append(flags[q])
        by_target = {}
        for letter, t in enumerate(dfa.delta[q]):
            by_target.setdefault(t, []).append(letter)
        lines.append(f"    state {name(q)}{' (' + ', '.join(tags) + ')' if tags else ''}")
        for t, letters in by_target.items():
            if t is None:
                lines.append(f"      -> (no transition)  [{' | '.join(letter_text(dfa.atoms, x) for x in letters)}]")
                continue
            guards = dfa.labels.get((q, t))
            shown = " || ".join(guards) if guards else " | ".join(letter_text(dfa.atoms, x) for x in letters)
            lines.append(f"      -> {name(t)}  [{shown}]  ({len(letters)} of {dfa.letters} letters)")
    return "\n".join(lines)


def distinguishing_word(a, b):
    """A shortest non-empty word on which the complete DFAs a and b (same atoms) disagree, as a
    list of letters, or None. BFS over the product on explicit letters; the start pair is judged
    only if a non-empty word leads back to it (the empty word is never judged)."""
    start = (a.initial, b.initial)
    parent = {}  # pair reached by a non-empty word -> (previous pair or None for the start, letter)
    queue = deque([None])
    while queue:
        key = queue.popleft()
        p = start if key is None else key
        for letter in range(a.letters):
            nxt = (a.delta[p[0]][letter], b.delta[p[1]][letter])
            if nxt in parent:
                continue
            parent[nxt] = (key, letter)
            if (nxt[0] in a.accepting) != (nxt[1] in b.accepting):
                word, k = [], nxt
                while k is not None:
                    k, x = parent[k]
                    word.append(x)
                return word[::-1]
            queue.append(nxt)
    return None


# ---------------------------------------------------------------------------------------------
# ltlf2dfa's DOT


class BoolParser:
    """Guards as ltlf2dfa prints them (sympy's str, lowercased): `~ & | ^`, parentheses, `true`,
    `false`, names, and the functions sympy may print (implies, equivalent, ite, xor, nand, nor)."""

    TOKEN = re.compile(r"\s*(?:(\(|\)|~|&|\||\^|,)|([a-z_][a-z0-9_]*))")

    def __init__(self, text):
        self.tokens = []
        pos = 0
        text = text.strip()
        while pos < len(text):
            m = self.TOKEN.match(text, pos)
            if not m or m.end() == pos:
                raise ValueError(f"cannot read guard {text!r} at {pos}")
            self.tokens.append(m.group(1) or m.group(2))
            pos = m.end()
            while pos < len(text) and text[pos].isspace():
                pos += 1
        self.i = 0

    def peek(self):
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self, expected=None):
        tok = self.peek()
        if tok is None or (expected is not None and tok != expected):
            raise ValueError(f"guard: expected {expected or 'a token'}, got {tok!r} in {self.tokens}")
        self.i += 1
        return tok

    def parse(self):
        e = self.disj()
        if self.peek() is not None:
            raise ValueError(f"guard: trailing {self.peek()!r} in {self.tokens}")
        return e

    def disj(self):
        e = self.xor()
        while self.peek() == "|":
            self.take()
            e = ("or", e, self.xor())
        return e

    def xor(self):
        e = self.conj()
        while self.peek() == "^":
            self.take()
            e = ("xor", e, self.conj())
        return e

    def conj(self):
        e = self.unary()
        while self.peek() == "&":
            self.take()
            e = ("and", e, self.unary())
        return e

    def unary(self):
        tok = self.take()
        if tok == "~":
            return ("not", self.unary())
        if tok == "(":
            e = self.disj()
            self.take(")")
            return e
        if tok in ("true", "false"):
            return ("const", tok == "true")
        if tok in ("implies", "equivalent", "ite", "xor", "nand", "nor", "and", "or", "not") and self.peek() == "(":
            self.take("(")
            args = [self.disj()]
            while self.peek() == ",":
                self.take()
                args.append(self.disj())
            self.take(")")
            return ("fn", tok, args)
        if re.fullmatch(r"[a-z_][a-z0-9_]*", tok):
            return ("var", tok)
        raise ValueError(f"guard: unexpected {tok!r}")


def eval_mask(e, env, full):
    """The letters where guard `e` holds, bit-parallel (`env`: atom -> its mask; `full`: every
    letter)."""
    k = e[0]
    if k == "const":
        return full if e[1] else 0
    if k == "var":
        return env[e[1]]
    if k == "not":
        return full ^ eval_mask(e[1], env, full)
    if k == "and":
        return eval_mask(e[1], env, full) & eval_mask(e[2], env, full)
    if k == "or":
        return eval_mask(e[1], env, full) | eval_mask(e[2], env, full)
    if k == "xor":
        return eval_mask(e[1], env, full) ^ eval_mask(e[2], env, full)
    name, args = e[1], [eval_mask(x, env, full) for x in e[2]]
    if name == "implies":
        return (full ^ args[0]) | args[1]
    if name == "equivalent":
        same_true, same_false = full, full
        for x in args:
            same_true &= x
            same_false &= full ^ x
        return same_true | same_false
    if name == "ite":
        return (args[0] & args[1]) | ((full ^ args[0]) & args[2])
    if name == "xor":
        acc = 0
        for x in args:
            acc ^= x
        return acc
    if name in ("nand", "and"):
        acc = full
        for x in args:
            acc &= x
        return full ^ acc if name == "nand" else acc
    if name in ("nor", "or"):
        acc = 0
        for x in args:
            acc |= x
        return full ^ acc if name == "nor" else acc
    if name == "not":
        return full ^ args[0]
    raise ValueError(name)


def bool_vars(e, acc):
    if e[0] == "var":
        acc.add(e[1])
    elif e[0] in ("not",):
        bool_vars(e[1], acc)
    elif e[0] in ("and", "or", "xor"):
        bool_vars(e[1], acc)
        bool_vars(e[2], acc)
    elif e[0] == "fn":
        for x in e[2]:
            bool_vars(x, acc)
    return acc


DOT_SKIP = re.compile(
    r"^\s*(digraph MONA_DFA \{|rankdir = LR;|center = true;|size = \"[0-9.,]+\";|"
    r"edge \[fontname = Courier\];|node \[height = \.5, width = \.5\];|"
    r"init \[shape = plaintext, label = \"\"\];|\})\s*$"
)
DOT_ACCEPT = re.compile(r"^\s*node \[shape = doublecircle\];((?:\s*\d+;)*)\s*$")
DOT_CIRCLE = re.compile(r"^\s*node \[shape = circle\];((?:\s*\d+;)*)\s*$")
DOT_INIT = re.compile(r"^\s*init -> (\d+);\s*$")
DOT_EDGE = re.compile(r'^\s*(\d+) -> (\d+) \[label="([^"]*)"\];\s*$')


def parse_mona_dot(dot, atoms):
    """ltlf2dfa's DOT -> DFA over `atoms` (states renumbered 0.. in order of appearance, the
    initial state first). Raises ValueError on anything unexpected, on a guard over a name not in
    `atoms`, and on non-determinism (a letter enabled on two edges of one state)."""
    accepting, initial, edges, states = [], None, [], []
    for line in dot.splitlines():
        if not line.strip() or DOT_SKIP.match(line):
            continue
        m = DOT_ACCEPT.match(line)
        if m:
            accepting += [int(x) for x in re.findall(r"\d+", m.group(1))]
            continue
        m = DOT_CIRCLE.match(line)
        if m:
            states += [int(x) for x in re.findall(r"\d+", m.group(1))]
            continue
        m = DOT_INIT.match(line)
        if m:
            if initial is not None:
                raise ValueError("two init arrows")
            initial = int(m.group(1))
            continue
        m = DOT_EDGE.match(line)
        if m:
            edges.append((int(m.group(1)), int(m.group(2)), m.group(3)))
            continue
        raise ValueError(f"unexpected DOT line: {line!r}")
    if initial is None:
        raise ValueError("no init arrow")
    names = [initial]
    for s in states + accepting + [x for e in edges for x in e[:2]]:
        if s not in names:
            names.append(s)
    index = {s: i for i, s in enumerate(names)}
    nl = 1 << len(atoms)
    env, full = atom_masks(atoms)
    delta = [[None] * nl for _ in names]
    labels = {}
    for src, dst, label in edges:
        expr = BoolParser(label).parse()
        unknown = bool_vars(expr, set()) - set(atoms)
        if unknown:
            raise ValueError(f"guard {label!r} names {sorted(unknown)}, not atoms of the formula")
        s, t = index[src], index[dst]
        labels.setdefault((s, t), []).append(label)
        for letter in mask_letters(eval_mask(expr, env, full)):
            if delta[s][letter] is not None:
                raise ValueError(f"non-deterministic at DOT state {src} on {letter_text(atoms, letter)}")
            delta[s][letter] = t
    return DFA(atoms, len(names), 0, {index[s] for s in accepting}, delta, labels, names)


# ---------------------------------------------------------------------------------------------
# tlc's artifact


def tlc_dfa(artifact, atoms):
    """The root task's automaton -> (DFA over `atoms`, trap states, structural problems)."""
    problems = []
    if artifact.get("format") != "tlc-fsa":
        problems.append(f"format is {artifact.get('format')!r}")
    task = artifact["tasks"][artifact.get("root", 0)]
    names = task["atom_names"]
    unknown = set(names) - set(atoms)
    if unknown:
        raise ValueError(f"tlc's atoms {sorted(unknown)} do not occur in the formula")
    aut = task["automaton"]
    states = aut["states"]
    n = len(states)
    nl = 1 << len(atoms)
    pos = [atoms.index(a) for a in names]
    env, full = atom_masks(atoms)
    delta = [[None] * nl for _ in range(n)]
    labels = {}
    for e in aut["edges"]:
        s, t = e["from"], e["to"]
        if (s, t) in labels:
            problems.append(f"two edges {s} -> {t}")
        labels.setdefault((s, t), []).append(f"{e.get('guard', '?')} = {' | '.join(e['cubes']) or 'no cube'}")
        for cube in e["cubes"]:
            if len(cube) != len(names):
                raise ValueError(f"cube {cube!r} has not one character per atom {names}")
            mask = full
            for c, p in zip(cube, pos):
                if c != "-":
                    mask &= env[atoms[p]] if c == "1" else full ^ env[atoms[p]]
            for letter in mask_letters(mask):
                if delta[s][letter] is not None and delta[s][letter] != t:
                    problems.append(f"non-deterministic at state {s} on {letter_text(atoms, letter)}")
                delta[s][letter] = t
    acc = {q for q, st in enumerate(states) if st.get("accepting")}
    traps = {q for q, st in enumerate(states) if st.get("trap")}
    dfa = DFA(atoms, n, aut.get("initial", 0), acc, delta, labels)
    if aut.get("initial", 0) != 0:
        problems.append(f"initial state is {aut.get('initial')}, not 0")
    if not dfa.is_complete():
        missing = [(q, letter_text(atoms, x)) for q in range(n) for x in range(nl) if delta[q][x] is None]
        problems.append(f"incomplete: no transition for {missing[:4]}{' ...' if len(missing) > 4 else ''}")
    else:
        dead = dfa.dead_states()
        if dead != traps:
            problems.append(f"states flagged trap {sorted(traps)}, but the rejecting sinks are {sorted(dead)}")
    return dfa, traps, problems


LTLF2DFA_CHILD = """
import sys
from ltlf2dfa.parser.ltlf import LTLfParser
sys.stdout.write(LTLfParser()(sys.argv[1]).to_dfa())
"""


def ltlf2dfa_child(text, limit):
    """ltlf2dfa's DOT for `text` from a child process of this Python (its session killed at
    `limit` seconds, MONA with it): (dot, None), (None, "timeout") or (None, error). ltlf2dfa
    also stops MONA itself after a while, and then fails reading its missing output: that
    counts as a time-out too."""
    proc = subprocess.Popen([sys.executable, "-c", LTLF2DFA_CHILD, text], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, 9)
        proc.communicate()
        return None, "timeout"
    if proc.returncode != 0:
        if "TypeError: argument of type 'bool' is not iterable" in err:
            return None, "timeout"  # MONA stopped by ltlf2dfa's own time limit
        return None, f"ltlf2dfa exited {proc.returncode}: {err.strip()[-2000:]}"
    return out, None


def run_tlc_batch(tlc, formulas, workdir):
    """One `tlc compile --formulas FILE` process over all formulas: (artifacts, wall seconds)."""
    path = os.path.join(workdir, "formulas.txt")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("".join(f + "\n" for f in formulas))
    out = os.path.join(workdir, "batch.json")
    t0 = time.perf_counter()
    proc = subprocess.run([tlc, "compile", "--formulas", path, "-o", out], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"tlc compile --formulas exited {proc.returncode}: {proc.stderr.strip()[:2000]}")
    with open(out, encoding="utf-8") as fh:
        text = fh.read()
    text_s = text.strip()
    if text_s.startswith("["):
        arts = json.loads(text_s)
    else:
        arts = [json.loads(line) for line in text_s.splitlines() if line.strip()]
    if len(arts) != len(formulas):
        raise RuntimeError(f"tlc compile --formulas gave {len(arts)} artifacts for {len(formulas)} formulas")
    return arts, wall


def run_tlc_spec(tlc, formulas, workdir):
    """All formulas as the tasks t0, t1, ... of one spec file, over predicates a..p (`a` is
    `xa > 0`), compiled by one `tlc compile` process: (one artifact per formula, wall seconds).
    Fails if the artifact does not hold every task."""
    path = os.path.join(workdir, "formulas.tl")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("// generated by tools/ltlf2dfa/crosscheck.py\n")
        fh.write("var " + ", ".join("x" + a for a in WIDE_POOL) + ";\n")
        fh.write("".join(f"pred {a} = x{a} > 0;\n" for a in WIDE_POOL))
        fh.write("".join(f"task t{i} = {f};\n" for i, f in enumerate(formulas)))
    out = os.path.join(workdir, "spec.json")
    t0 = time.perf_counter()
    proc = subprocess.run([tlc, "compile", path, "--task", "t0", "-o", out], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"tlc compile SPEC exited {proc.returncode}: {proc.stderr.strip()[:2000]}")
    with open(out, encoding="utf-8") as fh:
        art = json.load(fh)
    by_name = {t["name"]: t for t in art["tasks"]}
    missing = [f"t{i}" for i in range(len(formulas)) if f"t{i}" not in by_name]
    if missing:
        raise RuntimeError(f"the spec's artifact lacks {len(missing)} of its {len(formulas)} tasks")
    return [{"format": art.get("format"), "tasks": [by_name[f"t{i}"]], "root": 0}
            for i in range(len(formulas))], wall


def run_tlc_one(tlc, formula):
    t0 = time.perf_counter()
    proc = subprocess.run([tlc, "compile", "-e", formula, "-o", "-"], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        return None, wall, f"tlc compile exited {proc.returncode}: {proc.stderr.strip()[:2000]}"
    return json.loads(proc.stdout), wall, None


def tlc_supports_formulas(tlc):
    proc = subprocess.run([tlc, "compile", "--help"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"`{tlc} compile --help` failed: {proc.stderr.strip()[:500]}")
    return "--formulas" in proc.stdout


# ---------------------------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--count", type=int, default=DEFAULT_COUNT, help=f"number of formulas (default {DEFAULT_COUNT})")
    ap.add_argument("--seed", type=int, default=SEED, help=f"generator seed (default {SEED})")
    ap.add_argument("--tlc", default=None, help="tlc binary (default: target/release/tlc of the project)")
    ap.add_argument("--no-tlc", action="store_true", help="ltlf2dfa side only (self-test of the parsing)")
    ap.add_argument("--per-process", action="store_true", help="skip the one-process tlc run (timing per process only)")
    ap.add_argument("--formula", action="append", default=[], help="check these formulas instead of random ones")
    ap.add_argument("--list", action="store_true", help="print the generated formulas and exit")
    ap.add_argument("--atoms", default=None, metavar="LO-HI",
                    help="formulas over exactly k atoms, k from LO to HI (at most 16; e.g. 8-14), instead of 1..5")
    ap.add_argument("--mona-timeout", type=float, default=None, metavar="S",
                    help="run ltlf2dfa in a child process per formula and leave out the formulas it does "
                         "not finish within S seconds (default with --atoms: 60; otherwise none, in-process)")
    ap.add_argument("--words", type=int, default=100,
                    help="sampled words per formula for checking ltlf2dfa against SPEC section 2 (default 100)")
    ap.add_argument("-v", "--verbose", action="store_true", help="one line per formula")
    args = ap.parse_args()
    if args.mona_timeout is None and args.atoms:
        args.mona_timeout = 60.0

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(root, "target")
    tlc = args.tlc or os.path.join(target, "release", "tlc")

    if args.formula:
        items = []
        for text in args.formula:
            try:
                tree = parse_formula(text)
            except (ValueError, IndexError, TypeError) as exc:
                ap.error(f"--formula {text!r}: {exc}")
            items.append((text, sorted(formula_atoms(tree)), formula_size(tree), tree))
    else:
        atom_range = None
        if args.atoms:
            m = re.fullmatch(r"(\d+)-(\d+)", args.atoms)
            if not m or not 1 <= int(m.group(1)) <= int(m.group(2)) <= len(WIDE_POOL):
                ap.error(f"--atoms {args.atoms!r}: give LO-HI with 1 <= LO <= HI <= {len(WIDE_POOL)}")
            atom_range = (int(m.group(1)), int(m.group(2)))
        items = generate(args.seed, args.count, atom_range)
    if args.list:
        for text, _, size, _ in items:
            print(f"{size:3}  {text}")
        return 0
    formulas = [x[0] for x in items]
    if not args.no_tlc and not os.access(tlc, os.X_OK):
        ap.error(f"no tlc binary at {tlc} (build it with `cargo build --release`, or pass --tlc)")
    pool = WIDE_POOL if args.atoms else ATOM_POOL
    shape = (f"{args.atoms} atoms each, of {pool[0]}..{pool[-1]}, 2k to 2k + {WIDE_EXTRA_NODES} nodes"
             if args.atoms else f"atoms from {pool[0]}..{pool[-1]}, up to {MAX_NODES} nodes")
    print(f"crosscheck tlc vs ltlf2dfa+MONA: {len(items)} formulas, seed {args.seed}, {shape}")

    # --- ltlf2dfa, sequentially (it writes its MONA input in its package folder): in this
    # process, or with --mona-timeout one child process per formula, stopped at the limit
    mona_dots, mona_times, mona_errors = [], [], {}
    given_up = []
    t_all = time.perf_counter()
    if args.mona_timeout is None:
        from ltlf2dfa.parser.ltlf import LTLfParser  # noqa: E402  (the venv's package)

        parser = LTLfParser()
    for i, text in enumerate(formulas):
        t0 = time.perf_counter()
        if args.mona_timeout is not None:
            dot, err = ltlf2dfa_child(text, args.mona_timeout)
            if err == "timeout":
                given_up.append(i)
            elif err:
                mona_errors[i] = err
        else:
            try:
                dot = parser(text).to_dfa()
            except Exception as exc:  # MONA timeout gives a TypeError inside ltlf2dfa
                dot = None
                mona_errors[i] = f"{type(exc).__name__}: {exc}"
        mona_times.append(time.perf_counter() - t0)
        mona_dots.append(dot)
    mona_wall = time.perf_counter() - t_all
    if given_up:
        print(f"ltlf2dfa+MONA gave no DFA (within {args.mona_timeout:g} s, or MONA's own limit) for {len(given_up)} of "
              f"{len(items)} formulas; they are left out:")
        for i in given_up:
            print(f"  {formulas[i]}")
        keep = [i for i in range(len(items)) if i not in set(given_up)]
        if not keep:
            print("FAIL: no formula left to compare")
            return 1
        mona_wall -= sum(mona_times[i] for i in given_up)
        items = [items[i] for i in keep]
        formulas = [formulas[i] for i in keep]
        mona_dots = [mona_dots[i] for i in keep]
        mona_times = [mona_times[i] for i in keep]
        mona_errors = {keep.index(i): e for i, e in mona_errors.items()}

    # --- tlc: every formula by its own `tlc compile -e` process (these artifacts are checked),
    # then, for the timing, all formulas by one process if tlc can (and those artifacts must
    # give the same automata)
    tlc_arts, tlc_errors, batch_arts, batch_mode, batch_wall, tlc_pp_wall = [None] * len(items), {}, None, None, None, None
    if not args.no_tlc:
        tlc_pp_wall = 0.0
        for i, text in enumerate(formulas):
            art, wall, err = run_tlc_one(tlc, text)
            tlc_pp_wall += wall
            tlc_arts[i] = art
            if err:
                tlc_errors[i] = err
        if not args.per_process:
            with tempfile.TemporaryDirectory(prefix="crosscheck-") as wd:
                try:
                    if tlc_supports_formulas(tlc):
                        batch_arts, batch_wall = run_tlc_batch(tlc, formulas, wd)
                        batch_mode = "one `tlc compile --formulas FILE` process over all formulas (wall time)"
                    else:
                        batch_arts, batch_wall = run_tlc_spec(tlc, formulas, wd)
                        batch_mode = ("one `tlc compile SPEC.tl --task t0` process over a spec file that holds "
                                      "every formula as a task (wall time)")
                except RuntimeError as exc:
                    print(f"note: no one-process timing for tlc: {exc}")
                    batch_arts = None

    # --- compare
    failures = 0
    n_equiv = n_count = n_struct = n_minimal = 0
    sum_tlc_states = sum_mona_states = 0
    mona_raw_sink = 0
    word_rng = random.Random(args.seed + 1)
    n_semantic = 0
    n_batch_same = 0
    tlc_counts = []
    n_mona_eps = n_tlc_eps = n_raw_diff = n_mona_nosink_tlc_trap = 0
    for i, (text, atoms, size, tree) in enumerate(items):
        problems = []
        if i in mona_errors:
            problems.append(f"ltlf2dfa failed: {mona_errors[i]}")
            mona = None
        else:
            try:
                mona = parse_mona_dot(mona_dots[i], atoms)
            except ValueError as exc:
                problems.append(f"cannot read ltlf2dfa's DOT: {exc}")
                mona = None
        if mona is not None and mona.completed().dead_states():
            mona_raw_sink += 1
        if mona is not None:
            # ltlf2dfa's DFA against SPEC section 2 on sampled non-empty words: checks the DOT
            # reading and the convention that the state after the last letter decides
            mcomp = mona.completed()
            bad = [w for w in random_words(word_rng, atoms, args.words)
                   if reaches(mcomp, w) != holds(tree, word_valuations(atoms, w))]
            if bad:
                w = min(bad, key=len)
                problems.append(f"ltlf2dfa's DFA disagrees with the semantics of SPEC section 2 on "
                                f"{len(bad)} of {args.words} sampled words, e.g. {word_text(atoms, w)} "
                                f"(semantics: {'accept' if holds(tree, word_valuations(atoms, w)) else 'reject'})")
            else:
                n_semantic += 1
        if args.no_tlc:
            if mona is not None and not problems:
                m = mona.completed()
                nonempty = m.with_initial_verdict(False).minimised()
                print(f"{nonempty.n:3} states (non-empty words; raw {mona.n}{'' if mona.is_complete() else ' incomplete'}, "
                      f"initial {'accepting' if mona.initial in mona.accepting else 'rejecting'})  {text}")
            else:
                print(f"ERROR  {text}:")
                for p in problems:
                    print(f"  - {p}")
                failures += 1
            continue
        tdfa = traps = None
        if i in tlc_errors:
            problems.append(tlc_errors[i])
        else:
            try:
                tdfa, traps, tproblems = tlc_dfa(tlc_arts[i], atoms)
                problems += [f"tlc's DFA: {p}" for p in tproblems]
            except (ValueError, KeyError, IndexError, TypeError) as exc:
                problems.append(f"cannot read tlc's artifact: {exc!r}")
        if tdfa is not None and mona is not None:
            n_struct += 0 if any(p.startswith("tlc's DFA") for p in problems) else 1
            tc = tdfa.completed()
            tlc_eps = tc.initial in tc.accepting
            # MONA's DFA with the empty word's verdict set to tlc's (a fresh initial state)
            mc = mona.completed().with_initial_verdict(tlc_eps)
            word = distinguishing_word(tc, mc)
            tmin = tc.minimised()
            mmin = mc.minimised()
            if tmin.n == tdfa.n:
                n_minimal += 1
            if word is None:
                n_equiv += 1
            else:
                acc_t = reaches(tc, word)
                sem = holds(tree, word_valuations(atoms, word))
                problems.append(
                    "not equivalent: shortest distinguishing non-empty word "
                    f"({len(word)} letters) {word_text(atoms, word)}: "
                    f"tlc {'accepts' if acc_t else 'rejects'}, ltlf2dfa {'rejects' if acc_t else 'accepts'}; "
                    f"SPEC section 2 says {'accept' if sem else 'reject'} "
                    f"({'tlc' if sem != acc_t else 'ltlf2dfa'} is wrong)")
            if tdfa.n == mmin.n:
                n_count += 1
            else:
                problems.append(
                    f"state counts differ: tlc emits {tdfa.n} states (minimised: {tmin.n}), "
                    f"ltlf2dfa's minimal DFA after the accounting has {mmin.n}")
            sum_tlc_states += tdfa.n
            tlc_counts.append(tdfa.n)
            sum_mona_states += mmin.n
            n_mona_eps += mona.initial in mona.accepting
            n_tlc_eps += tlc_eps
            n_raw_diff += mona.completed().n != tdfa.n
            n_mona_nosink_tlc_trap += bool(traps) and not mona.is_complete()
            if batch_arts is not None:
                try:
                    bdfa = tlc_dfa(batch_arts[i], atoms)[0].completed()
                    bword = distinguishing_word(tc, bdfa)
                    if bword is None and bdfa.n == tc.n and (bdfa.initial in bdfa.accepting) == tlc_eps:
                        n_batch_same += 1
                    else:
                        problems.append(f"the one-process run ({batch_mode.split(' process')[0]}) gave another "
                                        f"automaton: {bdfa.n} states"
                                        + (f", differs on {word_text(atoms, bword)}" if bword else ""))
                except (ValueError, KeyError, IndexError, TypeError) as exc:
                    problems.append(f"cannot read the one-process artifact: {exc!r}")
            if args.verbose:
                print(f"  {'ok  ' if not problems else 'FAIL'} tlc {tdfa.n:3}  mona {mmin.n:3} "
                      f"(raw {mona.n}){'  ' + 'eps' if tlc_eps else ''}  {text}")
        if problems:
            failures += 1
            print(f"\nMISMATCH #{i}: {text}")
            for p in problems:
                print(f"  - {p}")
            if tdfa is not None:
                print(dump(tdfa, "tlc", {q: "trap" for q in traps}))
            if mona is not None:
                print(dump(mona, "ltlf2dfa (DOT state numbers)"))
            if mona_dots[i]:
                print("  ltlf2dfa's DOT:")
                print("\n".join("    " + line for line in mona_dots[i].splitlines()))

    n = len(items)
    print()
    if args.no_tlc:
        print(f"ltlf2dfa only: {n - failures}/{n} read and agreeing with SPEC section 2 on {args.words} "
              f"sampled words each; {mona_raw_sink} with a rejecting sink")
        print(f"ltlf2dfa: {n / mona_wall:.1f} formulas/s ({mona_wall:.2f} s, median {statistics.median(mona_times) * 1000:.1f} ms)")
        return 1 if failures else 0

    print("summary")
    print(f"  formulas:                         {n}")
    print(f"  language-equivalent (non-empty):  {n_equiv}/{n}")
    print(f"  same number of states:            {n_count}/{n}  (tlc states_total vs minimal ltlf2dfa after the accounting)")
    print(f"  tlc DFA minimal as emitted:       {n_minimal}/{n}")
    print(f"  tlc DFA structure as specified:   {n_struct}/{n}  (deterministic, complete, trap flags exact)")
    print(f"  states in total:                  tlc {sum_tlc_states}, ltlf2dfa {sum_mona_states}"
          + (f"  (tlc per formula: min {min(tlc_counts)}, median {statistics.median(tlc_counts):g}, "
             f"max {max(tlc_counts)})" if tlc_counts else ""))
    print(f"  ltlf2dfa DFAs with a sink:        {mona_raw_sink}/{n}")
    print(f"  ltlf2dfa vs SPEC section 2:       {n_semantic}/{n}  (agree on {args.words} sampled non-empty words each)")
    print()
    print(f"  ltlf2dfa accepts the empty word:  {n_mona_eps}/{n}  (its initial state is accepting); tlc's initial state "
          f"accepting: {n_tlc_eps}/{n}")
    print(f"  raw state counts differ:          {n_raw_diff}/{n}  (tlc states_total vs ltlf2dfa's DOT states, "
          f"before the accounting); ltlf2dfa DFA incomplete where tlc has a trap: {n_mona_nosink_tlc_trap}/{n}")
    hist_atoms = collections.Counter(len(x[1]) for x in items)
    hist_size = collections.Counter((x[2] - 1) // 5 for x in items)
    print("  distinct atoms per formula:       " + ", ".join(f"{k}: {hist_atoms[k]}" for k in sorted(hist_atoms)))
    print("  nodes per formula:                " + ", ".join(f"{5 * k + 1}-{5 * k + 5}: {hist_size[k]}" for k in sorted(hist_size)))
    if batch_arts is not None:
        print(f"  one-process tlc run, same DFAs:   {n_batch_same}/{n}")
    print()
    print("timing (same formulas, same run)")
    rows = []
    if batch_arts is not None:
        rows.append(("tlc (one process)", batch_wall, batch_mode))
    rows.append(("tlc (per process)", tlc_pp_wall, "one `tlc compile -e F -o -` process per formula (sum of wall times, process start included)"))
    rows.append(("ltlf2dfa", mona_wall,
                 f"ltlf2dfa {ltlf2dfa_version()} + MONA in one Python process, "
                 f"`LTLfParser()(f).to_dfa()` per formula, sequential (median {statistics.median(mona_times) * 1000:.1f} ms)"))
    print(f"  {'tool':<18} {'formulas':>8} {'seconds':>9} {'formulas/s':>11}  how")
    for name, wall, how in rows:
        print(f"  {name:<18} {n:>8} {wall:>9.3f} {n / wall:>11.1f}  {how}")
    tlc_wall = batch_wall if batch_arts is not None else tlc_pp_wall
    print(f"  tlc / ltlf2dfa throughput: {mona_wall / tlc_wall:.0f}x "
          f"({'one process' if batch_arts is not None else 'per process'}; per process: {mona_wall / tlc_pp_wall:.1f}x)")
    print()
    if failures:
        print(f"FAIL: {failures} of {n} formulas disagree (see MISMATCH above)")
        return 1
    print(f"OK: all {n} formulas language-equivalent on non-empty words with the same number of states")
    return 0


def ltlf2dfa_version():
    try:
        import importlib.metadata
        return importlib.metadata.version("ltlf2dfa")
    except Exception:  # pragma: no cover
        return "?"


def reaches(dfa, word):
    q = dfa.initial
    for x in word:
        q = dfa.delta[q][x]
    return q in dfa.accepting


if __name__ == "__main__":
    sys.exit(main())
