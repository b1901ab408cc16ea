//! A shared-node BDD manager for the translation.
//!
//! Every diagram of one translation lives in one [`Manager`]: nodes are hash-consed in a unique
//! table, so a diagram is a `u32` and two diagrams are equal exactly when their ids are, and the
//! Boolean operations keep a computed table, so a sub-problem met again (the same state's
//! expansion, the same obligations' conjunction) costs one lookup. Nothing is ever freed: a
//! manager lives as long as the translation it serves.
//!
//! Variables are numbered from 0 (the top of the order) upwards. The operations walk the
//! diagrams with explicit stacks, so their depth is not bounded by the thread's stack.

use rustc_hash::FxHashMap;

/// The `false` diagram.
pub(crate) const FALSE: u32 = 0;
/// The `true` diagram.
pub(crate) const TRUE: u32 = 1;

/// The variable of the terminals: below every variable.
const TERMINAL: u32 = u32::MAX;

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Op {
    And,
    Or,
    AndNot,
    /// A cofactor: (f, 2 var + value) is f with `var` fixed to `value`.
    Restrict,
}

/// A set of letters of a manager: the cube (`care`, `value`), or a diagram of the manager at
/// hand.
///
/// Letter classes are cubes more often than not, and a cube costs no node of the manager:
/// building it, its smallest letter and its guard are bit operations. A diagram may itself be
/// a cube until [`Manager::canonical`] makes it one; canonical labels are the same set exactly
/// when they are equal, as diagrams of one manager are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct Label {
    care: u64,
    /// The cube's values, within `care`; for a diagram (`care` = 0), its id + 1.
    value: u64,
}

impl Label {
    /// The empty set.
    pub(crate) const FALSE: Label = Label { care: 0, value: FALSE as u64 + 1 };

    /// Diagram `f`, as it is (see [`Manager::canonical`]).
    pub(crate) fn diagram_of(f: u32) -> Label {
        Label { care: 0, value: u64::from(f) + 1 }
    }

    /// The cube `(care, value)` (bits of `value` outside `care` are ignored).
    pub(crate) fn cube(care: u64, value: u64) -> Label {
        Label { care, value: value & care }
    }

    /// The label as a cube `(care, value)`, if it is one.
    pub(crate) fn as_cube(self) -> Option<(u64, u64)> {
        (self.care != 0 || self.value == 0).then_some((self.care, self.value))
    }

    /// The diagram of a label that is not a cube.
    fn diagram(self) -> Option<u32> {
        (self.care == 0 && self.value != 0).then(|| (self.value - 1) as u32)
    }
}

/// Hash-consed diagrams with a computed table.
pub(crate) struct Manager {
    /// (variable, low, high) of each node; 0 and 1 are the terminals.
    nodes: Vec<(u32, u32, u32)>,
    /// The unique table: open addressing over node ids, 0 for an empty slot (the terminals
    /// are never in it); at most half full.
    unique: Vec<u32>,
    /// The computed table, direct-mapped and lossy as in CUDD: (f, g, op + 1, result), op + 1
    /// = 0 for an empty entry. A lost entry costs only its recomputation.
    computed: Vec<(u32, u32, u32, u32)>,
    /// The smallest satisfying valuation of each node, once asked for (see
    /// [`min_letter`](Self::min_letter)): `None` until then.
    min_letters: Vec<Option<Option<u64>>>,
    /// Scratch space of [`support`](Self::support) and [`contains_cube`](Self::contains_cube),
    /// empty between calls.
    scratch: NodeMap,
    /// The stacks of [`apply`](Self::apply), [`cofactor`](Self::cofactor),
    /// [`support`](Self::support) and [`post_order`](Self::post_order), empty between calls:
    /// most calls are on small diagrams, where allocating them would be most of the cost.
    frames: Vec<Frame>,
    results: Vec<u32>,
    walk: Vec<(u32, bool)>,
    /// The nodes [`mk`](Self::mk) last returned, direct-mapped by their hash, (variable, low,
    /// high, id): the same node is often asked for again soon (a class's lower part is the
    /// same for many classes), and this small table answers it without the cache misses of
    /// the unique table and the node list. A slot is empty when its variable is `u32::MAX`.
    recent: Vec<(u32, u32, u32, u32)>,
}

/// The size of [`Manager`]'s table of recent nodes.
const RECENT: usize = 1 << 10;

/// A step of [`Manager::apply`]: solve (f, g), or build the node of `var` from the last two
/// results and cache it as the result of (f, g).
enum Frame {
    Call(u32, u32),
    Build(u32, u32, u32),
}

/// The computed table's smallest size.
const MIN_COMPUTED: usize = 1 << 8;

fn mix(a: u32, b: u32, c: u32) -> usize {
    let h = (u64::from(a) << 32 | u64::from(b)).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ u64::from(c).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
    (h ^ h >> 31) as usize
}

impl Manager {
    /// A manager holding only the terminals.
    pub(crate) fn new() -> Manager {
        Manager {
            nodes: vec![(TERMINAL, FALSE, FALSE), (TERMINAL, TRUE, TRUE)],
            unique: vec![0; 1 << 10],
            computed: vec![(0, 0, 0, 0); MIN_COMPUTED],
            min_letters: Vec::new(),
            scratch: NodeMap::default(),
            frames: Vec::new(),
            results: Vec::new(),
            walk: Vec::new(),
            recent: vec![(u32::MAX, 0, 0, 0); RECENT],
        }
    }

    /// The variable tested at node `f` (`u32::MAX` at the terminals).
    pub(crate) fn var(&self, f: u32) -> u32 {
        self.nodes[f as usize].0
    }

    /// The low child of `f`.
    pub(crate) fn low(&self, f: u32) -> u32 {
        self.nodes[f as usize].1
    }

    /// The high child of `f`.
    pub(crate) fn high(&self, f: u32) -> u32 {
        self.nodes[f as usize].2
    }

    /// Whether `f` is a terminal.
    pub(crate) fn is_terminal(f: u32) -> bool {
        f <= TRUE
    }

    /// The node `var ? high : low` (both children below `var`).
    pub(crate) fn mk(&mut self, var: u32, low: u32, high: u32) -> u32 {
        if low == high {
            return low;
        }
        debug_assert!(self.var(low) > var && self.var(high) > var);
        let h = mix(var, low, high);
        let recent = h & (RECENT - 1);
        let (v, l, r, id) = self.recent[recent];
        if (v, l, r) == (var, low, high) {
            return id;
        }
        let mask = self.unique.len() - 1;
        let mut i = h & mask;
        loop {
            let id = self.unique[i];
            if id == 0 {
                break;
            }
            if self.nodes[id as usize] == (var, low, high) {
                self.recent[recent] = (var, low, high, id);
                return id;
            }
            i = (i + 1) & mask;
        }
        let id = self.nodes.len() as u32;
        self.recent[recent] = (var, low, high, id);
        self.nodes.push((var, low, high));
        self.unique[i] = id;
        if self.nodes.len() * 2 > self.unique.len() {
            self.grow();
        }
        id
    }

    /// Doubles the unique table, and the computed table with it up to the node count.
    fn grow(&mut self) {
        let size = self.unique.len() * 2;
        let mut unique = vec![0u32; size];
        for (id, &(var, low, high)) in self.nodes.iter().enumerate().skip(2) {
            let mut i = mix(var, low, high) & (size - 1);
            while unique[i] != 0 {
                i = (i + 1) & (size - 1);
            }
            unique[i] = id as u32;
        }
        self.unique = unique;
        if self.computed.len() * 2 < self.nodes.len() {
            let size = self.computed.len() * 2;
            let mut computed = vec![(0, 0, 0, 0); size];
            for &e in &self.computed {
                if e.2 != 0 {
                    computed[mix(e.0, e.1, e.2) & (size - 1)] = e;
                }
            }
            self.computed = computed;
        }
    }

    /// The cached result of `op` on (f, g), if the computed table still has it.
    fn cached(&self, op: Op, f: u32, g: u32) -> Option<u32> {
        let tag = op as u32 + 1;
        let e = self.computed[mix(f, g, tag) & (self.computed.len() - 1)];
        (e.0 == f && e.1 == g && e.2 == tag).then_some(e.3)
    }

    fn cache(&mut self, op: Op, f: u32, g: u32, r: u32) {
        let tag = op as u32 + 1;
        let i = mix(f, g, tag) & (self.computed.len() - 1);
        self.computed[i] = (f, g, tag, r);
    }

    /// The diagram of variable `var`, or of its negation.
    pub(crate) fn literal(&mut self, var: u32, positive: bool) -> u32 {
        if positive {
            self.mk(var, FALSE, TRUE)
        } else {
            self.mk(var, TRUE, FALSE)
        }
    }

    /// The conjunction.
    pub(crate) fn and(&mut self, f: u32, g: u32) -> u32 {
        self.apply(Op::And, f, g)
    }

    /// The disjunction.
    pub(crate) fn or(&mut self, f: u32, g: u32) -> u32 {
        self.apply(Op::Or, f, g)
    }

    /// The letters of `f` not in `g`.
    pub(crate) fn and_not(&mut self, f: u32, g: u32) -> u32 {
        self.apply(Op::AndNot, f, g)
    }

    fn terminal_case(op: Op, f: u32, g: u32) -> Option<u32> {
        match op {
            Op::AndNot if f == FALSE || g == TRUE || f == g => Some(FALSE),
            Op::AndNot if g == FALSE => Some(f),
            Op::AndNot => None,
            Op::And if f == FALSE || g == FALSE => Some(FALSE),
            Op::And if f == TRUE || f == g => Some(g),
            Op::And if g == TRUE => Some(f),
            Op::Or if f == TRUE || g == TRUE => Some(TRUE),
            Op::Or if f == FALSE || f == g => Some(g),
            Op::Or if g == FALSE => Some(f),
            _ => None,
        }
    }

    /// `op` on (f, g), by Shannon expansion with the computed table (for [`Op::Restrict`], g is
    /// the code of the variable and value fixed).
    fn apply(&mut self, op: Op, f: u32, g: u32) -> u32 {
        let key = |f: u32, g: u32| {
            if f <= g || matches!(op, Op::AndNot | Op::Restrict) {
                (f, g)
            } else {
                (g, f)
            }
        };
        let mut stack = std::mem::take(&mut self.frames);
        let mut results = std::mem::take(&mut self.results);
        stack.push(Frame::Call(f, g));
        while let Some(frame) = stack.pop() {
            match frame {
                Frame::Call(f, code) if op == Op::Restrict => {
                    let (v, low, high) = self.nodes[f as usize];
                    let var = code >> 1;
                    // the terminals' variable is above every variable
                    if v > var {
                        results.push(f);
                    } else if v == var {
                        results.push(if code & 1 == 1 { high } else { low });
                    } else if let Some(r) = self.cached(op, f, code) {
                        results.push(r);
                    } else {
                        stack.push(Frame::Build(v, f, code));
                        stack.push(Frame::Call(high, code));
                        stack.push(Frame::Call(low, code));
                    }
                }
                Frame::Call(f, g) => {
                    if let Some(r) = Self::terminal_case(op, f, g) {
                        results.push(r);
                        continue;
                    }
                    let (a, b) = key(f, g);
                    if let Some(r) = self.cached(op, a, b) {
                        results.push(r);
                        continue;
                    }
                    let v = self.var(f).min(self.var(g));
                    let (f0, f1) = self.cofactors(f, v);
                    let (g0, g1) = self.cofactors(g, v);
                    stack.push(Frame::Build(v, f, g));
                    stack.push(Frame::Call(f1, g1));
                    stack.push(Frame::Call(f0, g0));
                }
                Frame::Build(v, f, g) => {
                    // past the deadline, one costly operation is cancelled (limits.rs)
                    super::limits::poll();
                    let high = results.pop().expect("the high result");
                    let low = results.pop().expect("the low result");
                    let r = self.mk(v, low, high);
                    let (a, b) = key(f, g);
                    self.cache(op, a, b, r);
                    results.push(r);
                }
            }
        }
        let r = results.pop().expect("the result");
        self.frames = stack;
        self.results = results;
        r
    }

    /// The cofactors of `f` on `var`, which is at or above `f`'s top variable.
    fn cofactors(&self, f: u32, var: u32) -> (u32, u32) {
        let (v, low, high) = self.nodes[f as usize];
        if v == var {
            (low, high)
        } else {
            (f, f)
        }
    }

    /// `f` with the variables of `values` fixed (`values` sorted by variable).
    pub(crate) fn restrict(&mut self, f: u32, values: &[(u32, bool)]) -> u32 {
        debug_assert!(values.windows(2).all(|w| w[0].0 < w[1].0));
        values.iter().rev().fold(f, |g, &(var, value)| self.cofactor(g, var, value))
    }

    /// `f` with `var` fixed to `value`. Results are kept in the computed table, node by node,
    /// so the cofactors of diagrams that share nodes share their work.
    fn cofactor(&mut self, f: u32, var: u32, value: bool) -> u32 {
        self.apply(Op::Restrict, f, var << 1 | u32::from(value))
    }

    /// The nodes reachable from `f` into `order`, children before parents (so `f` last), not
    /// descending below the nodes where `is_leaf` holds (terminals must be leaves); `place` is
    /// cleared and given each node's place in that order. Among siblings the high child's part
    /// comes first.
    pub(crate) fn post_order(
        &mut self,
        f: u32,
        is_leaf: impl Fn(&Manager, u32) -> bool,
        place: &mut NodeMap,
        order: &mut Vec<u32>,
    ) {
        order.clear();
        place.clear();
        let mut stack = std::mem::take(&mut self.walk);
        stack.push((f, false));
        while let Some((p, expanded)) = stack.pop() {
            if place.get(p).is_some() {
                continue;
            }
            if expanded || is_leaf(self, p) {
                place.insert(p, order.len() as u32);
                order.push(p);
            } else {
                stack.push((p, true));
                stack.push((self.low(p), false));
                stack.push((self.high(p), false));
            }
        }
        self.walk = stack;
    }

    /// The variables `f` depends on, in increasing order.
    pub(crate) fn support(&mut self, f: u32) -> Vec<u32> {
        let mut seen = std::mem::take(&mut self.scratch);
        let mut stack = std::mem::take(&mut self.walk);
        let mut vars = Vec::with_capacity(8);
        stack.push((f, false));
        while let Some((g, _)) = stack.pop() {
            if Self::is_terminal(g) || seen.get(g).is_some() {
                continue;
            }
            seen.insert(g, 0);
            let (v, low, high) = self.nodes[g as usize];
            vars.push(v);
            stack.push((low, false));
            stack.push((high, false));
        }
        seen.clear();
        self.scratch = seen;
        self.walk = stack;
        vars.sort_unstable();
        vars.dedup();
        vars
    }

    /// The cube with the variables of `care` set to the bits of `value` (variable i is bit i).
    pub(crate) fn cube(&mut self, care: u64, value: u64) -> u32 {
        let mut f = TRUE;
        let mut rest = care;
        while rest != 0 {
            let v = 63 - rest.leading_zeros();
            rest &= !(1 << v);
            f = if value >> v & 1 == 1 { self.mk(v, FALSE, f) } else { self.mk(v, f, FALSE) };
        }
        f
    }

    /// The label of diagram `f`, a cube if `f` is one.
    pub(crate) fn label(&self, f: u32) -> Label {
        match self.as_cube(f) {
            Some((care, value)) => Label::cube(care, value),
            None => Label::diagram_of(f),
        }
    }

    /// `l` made canonical: a cube if it is one.
    pub(crate) fn canonical(&self, l: Label) -> Label {
        match l.diagram() {
            Some(f) => self.label(f),
            None => l,
        }
    }

    /// The diagram of label `l`.
    pub(crate) fn diagram(&mut self, l: Label) -> u32 {
        match l.diagram() {
            Some(f) => f,
            None => self.cube(l.care, l.value),
        }
    }

    /// The union of two labels (canonical if both are cubes).
    pub(crate) fn or_label(&mut self, a: Label, b: Label) -> Label {
        if let (Some((ca, va)), Some((cb, vb))) = (a.as_cube(), b.as_cube()) {
            if ca & !cb == 0 && (va ^ vb) & ca == 0 {
                return a; // b is within a
            }
            if cb & !ca == 0 && (va ^ vb) & cb == 0 {
                return b;
            }
            let differ = va ^ vb;
            if ca == cb && differ.count_ones() == 1 {
                return Label::cube(ca & !differ, va);
            }
        }
        let (f, g) = (self.diagram(a), self.diagram(b));
        Label::diagram_of(self.or(f, g))
    }

    /// The smallest letter of `l`, read as a number, or `None` if `l` is empty.
    pub(crate) fn min_letter_of(&mut self, l: Label) -> Option<u64> {
        match l.diagram() {
            Some(f) => self.min_letter(f),
            None => Some(l.value),
        }
    }

    /// `f` as a cube `(care, value)` if it is one (`TRUE` is the cube with no literal), else
    /// `None`.
    pub(crate) fn as_cube(&self, f: u32) -> Option<(u64, u64)> {
        let (mut care, mut value) = (0u64, 0u64);
        let mut p = f;
        while !Manager::is_terminal(p) {
            let bit = 1u64 << self.var(p);
            care |= bit;
            p = match (self.low(p), self.high(p)) {
                (FALSE, high) => {
                    value |= bit;
                    high
                }
                (low, FALSE) => low,
                _ => return None,
            };
        }
        (p == TRUE).then_some((care, value))
    }

    /// The number of satisfying valuations of `f` over variables 0..`vars` (all of `f`'s among
    /// them).
    pub(crate) fn count(&self, f: u32, vars: u32) -> u128 {
        fn walk(m: &Manager, f: u32, vars: u32, memo: &mut FxHashMap<u32, u128>) -> u128 {
            if f == FALSE {
                return 0;
            }
            if f == TRUE {
                return 1;
            }
            if let Some(&c) = memo.get(&f) {
                return c;
            }
            let (v, low, high) = m.nodes[f as usize];
            let level = |g: u32| if Manager::is_terminal(g) { vars } else { m.var(g) };
            let c = (walk(m, low, vars, memo) << (level(low) - v - 1))
                + (walk(m, high, vars, memo) << (level(high) - v - 1));
            memo.insert(f, c);
            c
        }
        let top = if Self::is_terminal(f) { vars } else { self.var(f) };
        walk(self, f, vars, &mut FxHashMap::default()) << top
    }

    /// The smallest satisfying valuation of `f` as a number (variable i is bit i), for `f`
    /// over variables below 64.
    pub(crate) fn min_letter(&mut self, f: u32) -> Option<u64> {
        // a node's smallest valuation depends on the node alone: it is kept across calls
        fn walk(m: &mut Manager, f: u32) -> Option<u64> {
            match f {
                FALSE => return None,
                TRUE => return Some(0),
                _ => {}
            }
            if let Some(r) = m.min_letters[f as usize] {
                return r;
            }
            let (v, low, high) = m.nodes[f as usize];
            let lo = walk(m, low);
            let hi = walk(m, high).map(|h| h | 1 << v);
            let r = match (lo, hi) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            m.min_letters[f as usize] = Some(r);
            r
        }
        self.min_letters.resize(self.nodes.len(), None);
        walk(self, f)
    }

    /// Whether every valuation of the cube (`care`, `value`) satisfies `f`.
    pub(crate) fn contains_cube(&mut self, f: u32, care: u64, value: u64) -> bool {
        /// Each node's answer in `memo`, 1 for yes and 0 for no.
        fn walk(
            nodes: &[(u32, u32, u32)],
            f: u32,
            care: u64,
            value: u64,
            memo: &mut NodeMap,
        ) -> bool {
            if Manager::is_terminal(f) {
                return f == TRUE;
            }
            if let Some(r) = memo.get(f) {
                return r == 1;
            }
            let (v, low, high) = nodes[f as usize];
            let r = if care >> v & 1 == 1 {
                walk(nodes, if value >> v & 1 == 1 { high } else { low }, care, value, memo)
            } else {
                walk(nodes, low, care, value, memo) && walk(nodes, high, care, value, memo)
            };
            memo.insert(f, u32::from(r));
            r
        }
        let mut memo = std::mem::take(&mut self.scratch);
        let r = walk(&self.nodes, f, care, value, &mut memo);
        memo.clear();
        self.scratch = memo;
        r
    }
}

/// A map from the nodes of a manager to numbers, kept from one walk to the next: it is a table
/// indexed by node id, and clearing it costs what was inserted since the last clear.
#[derive(Default)]
pub(crate) struct NodeMap {
    /// Each node's number, `u32::MAX` where absent.
    value: Vec<u32>,
    /// The nodes inserted since the last clear.
    keys: Vec<u32>,
}

impl NodeMap {
    /// The number of node `p`, if it has one.
    pub(crate) fn get(&self, p: u32) -> Option<u32> {
        self.value.get(p as usize).copied().filter(|&v| v != u32::MAX)
    }

    /// Gives node `p` the number `v` (below `u32::MAX`).
    pub(crate) fn insert(&mut self, p: u32, v: u32) {
        if self.value.len() <= p as usize {
            self.value.resize((p as usize + 1).next_power_of_two().max(256), u32::MAX);
        }
        if self.value[p as usize] == u32::MAX {
            self.keys.push(p);
        }
        self.value[p as usize] = v;
    }

    /// Removes every node.
    pub(crate) fn clear(&mut self) {
        for p in self.keys.drain(..) {
            self.value[p as usize] = u32::MAX;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The truth table of `f` over variables 0..n, bit l of the letter being variable l.
    fn table(m: &Manager, f: u32, n: u32) -> Vec<bool> {
        (0..1u32 << n)
            .map(|l| {
                let mut g = f;
                while !Manager::is_terminal(g) {
                    g = if l >> m.var(g) & 1 == 1 { m.high(g) } else { m.low(g) };
                }
                g == TRUE
            })
            .collect()
    }

    #[test]
    fn operations_agree_with_truth_tables_and_are_canonical() {
        let mut m = Manager::new();
        let n = 4;
        let x: Vec<u32> = (0..n).map(|v| m.literal(v, true)).collect();
        let nx: Vec<u32> = (0..n).map(|v| m.literal(v, false)).collect();
        // (x0 & !x2) | (x1 & x3) | (!x0 & x3), built two ways
        let a = m.and(x[0], nx[2]);
        let b = m.and(x[1], x[3]);
        let c = m.and(nx[0], x[3]);
        let ab = m.or(a, b);
        let f = m.or(ab, c);
        let bc = m.or(c, b);
        let g = m.or(bc, a);
        assert_eq!(f, g);
        let expect = |l: u32| {
            let bit = |i: u32| l >> i & 1 == 1;
            (bit(0) && !bit(2)) || (bit(1) && bit(3)) || (!bit(0) && bit(3))
        };
        assert_eq!(table(&m, f, n), (0..16).map(expect).collect::<Vec<_>>());
        let r = m.restrict(f, &[(0, true), (3, false)]);
        let expect_r = (0..16).map(|l| expect((l | 1) & !8)).collect::<Vec<_>>();
        assert_eq!(table(&m, r, n), expect_r);
        assert_eq!(m.support(r), vec![2]);
        assert_eq!(m.support(f), vec![0, 1, 2, 3]);
        let fa = m.and(f, nx[3]);
        let expect_fa = (0..16).map(|l| expect(l) && l & 8 == 0).collect::<Vec<_>>();
        assert_eq!(table(&m, fa, n), expect_fa);
    }

    /// The labels' operations agree with the diagrams', and a set is a cube label exactly when
    /// it is a cube, over every pair of sets of 3 variables among the cubes and a few others.
    #[test]
    fn labels_agree_with_diagrams_and_are_canonical() {
        let mut m = Manager::new();
        let n = 3u32;
        // every cube over 3 variables (care, value within care), and some sets that are not
        let mut sets: Vec<u32> = Vec::new();
        for care in 0..8u64 {
            for value in 0..8u64 {
                if value & !care == 0 {
                    sets.push(m.cube(care, value));
                }
            }
        }
        let (x0, x1, x2) = (m.literal(0, true), m.literal(1, true), m.literal(2, false));
        let x01 = m.or(x0, x1);
        let x012 = m.and(x01, x2);
        sets.extend([FALSE, x01, x012]);
        let is_cube = |m: &Manager, f: u32| {
            let t = table(m, f, n);
            (0..8u64).any(|care| {
                (0..8u64)
                    .filter(|v| v & !care == 0)
                    .any(|value| (0..8u64).all(|l| t[l as usize] == (l & care == value)))
            })
        };
        for &f in &sets {
            let l = m.label(f);
            assert_eq!(l.as_cube().is_some(), is_cube(&m, f), "cube or not: {f}");
            assert_eq!(m.diagram(l), f);
            for &g in &sets {
                let k = m.label(g);
                let or = m.or(f, g);
                let union = m.or_label(l, k);
                assert_eq!(m.canonical(union), m.label(or));
                let (raw_f, raw_g) = (Label::diagram_of(f), Label::diagram_of(g));
                let union = m.or_label(raw_f, raw_g);
                assert_eq!(m.canonical(union), m.label(or));
                assert_eq!(m.min_letter_of(l), m.min_letter(f));
                assert_eq!(m.min_letter_of(raw_f), m.min_letter(f));
            }
        }
    }
}
