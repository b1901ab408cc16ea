//! Sets of letters as binary decision diagrams.
//!
//! A letter is a valuation of an automaton's atoms, written as a `u64` whose bit i is atom i
//! (so an automaton reads at most [`MAX_ATOMS`](super::MAX_ATOMS) atoms). A [`Letters`] is a set
//! of letters as a reduced ordered BDD of `biodivine-lib-bdd` whose variable i is atom i: the
//! cost of every operation follows the size of the diagram, never the 2^atoms letters.
//!
//! Every diagram here is kept in one canonical layout (the nodes in post-order of a depth-first
//! walk from the root that takes the high edge first, which is the layout `biodivine-lib-bdd`'s
//! Boolean operations produce), so two sets are equal exactly when their diagrams are equal, and
//! sets can be hashed. Diagrams built here node by node go through [`Builder`], which lays them
//! out that way.

use biodivine_lib_bdd::{Bdd, BddNode, BddPointer, BddVariable};
use rustc_hash::FxHashMap;

use super::bdd::{Manager, NodeMap};

/// A set of letters over a fixed number of atoms.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Letters(Bdd);

/// Where [`Letters::substitute`] sends an atom.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    /// Atom j of the result.
    Atom(usize),
    /// A constant.
    Const(bool),
}

impl Letters {
    /// Every letter over `atoms` atoms.
    pub fn all(atoms: usize) -> Letters {
        Letters(Builder::new(vars(atoms)).finish(ONE))
    }

    /// No letter.
    pub fn none(atoms: usize) -> Letters {
        Letters(Builder::new(vars(atoms)).finish(ZERO))
    }

    /// The letters where atom `i` is `positive`.
    pub fn literal(atoms: usize, i: usize, positive: bool) -> Letters {
        Letters::cube(atoms, 1 << i, if positive { 1 << i } else { 0 })
    }

    /// The letters where the atoms in `care` have the values of `value`.
    pub fn cube(atoms: usize, care: u64, value: u64) -> Letters {
        let mut b = Builder::new(vars(atoms));
        let mut root = ONE;
        for i in (0..atoms).rev().filter(|i| care >> i & 1 == 1) {
            root = if value >> i & 1 == 1 {
                b.mk(i as u16, ZERO, root)
            } else {
                b.mk(i as u16, root, ZERO)
            };
        }
        Letters(b.finish(root))
    }

    /// The letters `f` holds on, by enumeration (for small alphabets and tests).
    pub fn from_fn(atoms: usize, f: impl Fn(u64) -> bool) -> Letters {
        assert!(atoms <= 20, "enumerates 2^atoms letters");
        let mut b = Builder::new(vars(atoms));
        // level by level, bottom-up: the diagram of each subcube
        let mut level: Vec<u32> =
            (0..1u64 << atoms).map(|l| if f(l) { ONE } else { ZERO }).collect();
        for i in (0..atoms).rev() {
            // entries are indexed by atoms 0..=i; pair them on atom i, the deepest left
            let stride = 1usize << i;
            level =
                (0..stride).map(|low| b.mk(i as u16, level[low], level[low + stride])).collect();
        }
        Letters(b.finish(level[0]))
    }

    /// The number of atoms.
    pub fn atoms(&self) -> usize {
        usize::from(self.0.num_vars())
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.0.is_false()
    }

    /// Whether the set holds every letter.
    pub fn is_all(&self) -> bool {
        self.0.is_true()
    }

    /// The intersection.
    pub fn and(&self, other: &Letters) -> Letters {
        if self.is_all() || other.is_empty() {
            return other.clone();
        }
        if other.is_all() || self.is_empty() {
            return self.clone();
        }
        Letters(self.0.and(&other.0))
    }

    /// The union.
    pub fn or(&self, other: &Letters) -> Letters {
        if self.is_empty() || other.is_all() {
            return other.clone();
        }
        if other.is_empty() || self.is_all() {
            return self.clone();
        }
        Letters(self.0.or(&other.0))
    }

    /// The letters of `self` not in `other`.
    pub fn minus(&self, other: &Letters) -> Letters {
        if other.is_empty() || self.is_empty() {
            return self.clone();
        }
        Letters(self.0.and_not(&other.0))
    }

    /// The complement.
    pub fn not(&self) -> Letters {
        Letters(self.0.not())
    }

    /// Whether the two sets share a letter.
    pub fn intersects(&self, other: &Letters) -> bool {
        !self.and(other).is_empty()
    }

    /// Whether every letter of `self` is in `other`.
    pub fn is_subset(&self, other: &Letters) -> bool {
        self.minus(other).is_empty()
    }

    /// Whether the set holds `letter`.
    pub fn contains(&self, letter: u64) -> bool {
        let bdd = &self.0;
        let mut p = bdd.root_pointer();
        while !p.is_terminal() {
            let v = bdd.var_of(p).to_index();
            p = if letter >> v & 1 == 1 { bdd.high_link_of(p) } else { bdd.low_link_of(p) };
        }
        p.is_one()
    }

    /// The smallest letter of the set, as a number (atom 0 is the least significant bit).
    pub fn min_letter(&self) -> Option<u64> {
        let bdd = &self.0;
        let mut best: Vec<Option<u64>> = Vec::with_capacity(bdd.size());
        for p in bdd.pointers() {
            let value = if p.is_zero() {
                None
            } else if p.is_one() {
                Some(0)
            } else {
                let v = bdd.var_of(p).to_index();
                let lo = best[bdd.low_link_of(p).to_index()];
                let hi = best[bdd.high_link_of(p).to_index()].map(|h| h | 1 << v);
                match (lo, hi) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                }
            };
            best.push(value);
        }
        best[bdd.root_pointer().to_index()]
    }

    /// The set as one cube (care, value), if it is one (the empty set is not).
    pub fn as_cube(&self) -> Option<(u64, u64)> {
        let bdd = &self.0;
        let (mut care, mut value) = (0u64, 0u64);
        let mut p = bdd.root_pointer();
        while !p.is_terminal() {
            let v = bdd.var_of(p).to_index();
            let (lo, hi) = (bdd.low_link_of(p), bdd.high_link_of(p));
            care |= 1 << v;
            if lo.is_zero() {
                value |= 1 << v;
                p = hi;
            } else if hi.is_zero() {
                p = lo;
            } else {
                return None;
            }
        }
        p.is_one().then_some((care, value))
    }

    /// The number of letters in the set.
    pub fn count(&self) -> u128 {
        let bdd = &self.0;
        let n = self.atoms() as u32;
        let level =
            |p: BddPointer| if p.is_terminal() { n } else { bdd.var_of(p).to_index() as u32 };
        let mut count: Vec<u128> = Vec::with_capacity(bdd.size());
        for p in bdd.pointers() {
            let c = if p.is_zero() {
                0
            } else if p.is_one() {
                1
            } else {
                let v = level(p);
                let (lo, hi) = (bdd.low_link_of(p), bdd.high_link_of(p));
                (count[lo.to_index()] << (level(lo) - v - 1))
                    + (count[hi.to_index()] << (level(hi) - v - 1))
            };
            count.push(c);
        }
        let root = bdd.root_pointer();
        count[root.to_index()] << level(root)
    }

    /// Whether every letter of the cube (`care`, `value`) is in the set.
    pub fn contains_cube(&self, care: u64, value: u64) -> bool {
        let bdd = &self.0;
        let mut memo: FxHashMap<u32, bool> = FxHashMap::default();
        fn walk(
            bdd: &Bdd,
            p: BddPointer,
            care: u64,
            value: u64,
            memo: &mut FxHashMap<u32, bool>,
        ) -> bool {
            if p.is_terminal() {
                return p.is_one();
            }
            if let Some(&r) = memo.get(&(p.to_index() as u32)) {
                return r;
            }
            let v = bdd.var_of(p).to_index();
            let (lo, hi) = (bdd.low_link_of(p), bdd.high_link_of(p));
            let r = if care >> v & 1 == 1 {
                walk(bdd, if value >> v & 1 == 1 { hi } else { lo }, care, value, memo)
            } else {
                walk(bdd, lo, care, value, memo) && walk(bdd, hi, care, value, memo)
            };
            memo.insert(p.to_index() as u32, r);
            r
        }
        walk(bdd, bdd.root_pointer(), care, value, &mut memo)
    }

    /// The set over `atoms` atoms of the letters whose image is in `self`, where atom i of
    /// `self` reads `input(i)` (an atom of the result, or a constant).
    pub fn substitute(&self, atoms: usize, input: impl Fn(usize) -> Input) -> Letters {
        let bdd = &self.0;
        let mut image: Vec<Letters> = Vec::with_capacity(bdd.size());
        for p in bdd.pointers() {
            let l = if p.is_zero() {
                Letters::none(atoms)
            } else if p.is_one() {
                Letters::all(atoms)
            } else {
                let lo = &image[bdd.low_link_of(p).to_index()];
                let hi = &image[bdd.high_link_of(p).to_index()];
                match input(bdd.var_of(p).to_index()) {
                    Input::Const(true) => hi.clone(),
                    Input::Const(false) => lo.clone(),
                    Input::Atom(j) => {
                        let x = Letters::literal(atoms, j, true);
                        x.and(hi).or(&x.not().and(lo))
                    }
                }
            };
            image.push(l);
        }
        image.pop().expect("a diagram has a root")
    }

    /// The set as a diagram of `manager` (atom i its variable i).
    pub(crate) fn to_manager(&self, manager: &mut Manager) -> u32 {
        let bdd = &self.0;
        let mut image: Vec<u32> = Vec::with_capacity(bdd.size());
        for p in bdd.pointers() {
            let node = if p.is_terminal() {
                u32::from(p.is_one())
            } else {
                let lo = image[bdd.low_link_of(p).to_index()];
                let hi = image[bdd.high_link_of(p).to_index()];
                manager.mk(bdd.var_of(p).to_index() as u32, lo, hi)
            };
            image.push(node);
        }
        *image.last().expect("a root")
    }
}

fn vars(atoms: usize) -> u16 {
    u16::try_from(atoms).expect("at most 64 atoms")
}

/// The index of the `false` terminal in a [`Builder`].
pub(crate) const ZERO: u32 = 0;
/// The index of the `true` terminal in a [`Builder`].
pub(crate) const ONE: u32 = 1;

/// Builds reduced diagrams node by node (hash-consed), then lays them out canonically.
pub(crate) struct Builder {
    num_vars: u16,
    nodes: Vec<(u16, u32, u32)>,
    unique: FxHashMap<(u16, u32, u32), u32>,
}

impl Builder {
    /// A builder of diagrams over `num_vars` variables.
    pub(crate) fn new(num_vars: u16) -> Builder {
        Builder {
            num_vars,
            nodes: vec![(num_vars, 0, 0), (num_vars, 1, 1)],
            unique: FxHashMap::default(),
        }
    }

    /// The node `var ? hi : lo` (children below `var` in the order).
    pub(crate) fn mk(&mut self, var: u16, lo: u32, hi: u32) -> u32 {
        if lo == hi {
            return lo;
        }
        debug_assert!(self.nodes[lo as usize].0 > var && self.nodes[hi as usize].0 > var);
        let next = self.nodes.len() as u32;
        *self.unique.entry((var, lo, hi)).or_insert_with(|| {
            self.nodes.push((var, lo, hi));
            next
        })
    }

    /// The diagram rooted at `root`.
    pub(crate) fn finish(&self, root: u32) -> Bdd {
        let mut index = vec![u32::MAX; self.nodes.len()];
        let node = |p: u32| self.nodes[p as usize];
        copy_canonical(self.num_vars, root, &mut index, node, (&mut Vec::new(), &mut Vec::new()))
    }
}

/// Copies diagrams of a [`Manager`] out as [`Letters`], keeping its buffers from one copy to
/// the next (a copy costs what the diagram costs, and one allocation).
#[derive(Default)]
pub(crate) struct Export {
    /// The copy's index of each manager node copied so far.
    index: NodeMap,
    out: Vec<BddNode>,
    stack: Vec<(u32, bool)>,
}

impl NodeIndex for NodeMap {
    fn get(&self, p: u32) -> Option<u32> {
        NodeMap::get(self, p)
    }
    fn set(&mut self, p: u32, i: u32) {
        self.insert(p, i);
    }
}

impl Export {
    /// The set of diagram `f` of `manager`, over `atoms` atoms (its variable i atom i, every
    /// variable of `f` below `atoms`).
    pub(crate) fn letters(&mut self, atoms: usize, manager: &Manager, f: u32) -> Letters {
        if let Some(cube) = self.cube(atoms, manager, f) {
            return cube;
        }
        self.index.clear();
        let bdd = copy_canonical(
            vars(atoms),
            f,
            &mut self.index,
            |p| (manager.var(p) as u16, manager.low(p), manager.high(p)),
            (&mut self.out, &mut self.stack),
        );
        Letters(bdd)
    }

    /// The set of `f` if `f` is a cube (a path with `false` beside every node), laid out as
    /// [`copy_canonical`] would lay it out (the bottom node first), without an index.
    fn cube(&mut self, atoms: usize, manager: &Manager, f: u32) -> Option<Letters> {
        if f == ZERO {
            return None;
        }
        self.stack.clear();
        let mut p = f;
        while !Manager::is_terminal(p) {
            let (low, high) = (manager.low(p), manager.high(p));
            let positive = match (low, high) {
                (ZERO, _) => true,
                (_, ZERO) => false,
                _ => return None,
            };
            self.stack.push((p, positive));
            p = if positive { high } else { low };
        }
        let num_vars = vars(atoms);
        self.out.clear();
        self.out.extend([BddNode::mk_zero(num_vars), BddNode::mk_one(num_vars)]);
        let mut below = BddPointer::from_index(ONE as usize);
        let zero = BddPointer::from_index(ZERO as usize);
        for &(p, positive) in self.stack.iter().rev() {
            let var = BddVariable::from_index(manager.var(p) as usize);
            let (low, high) = if positive { (zero, below) } else { (below, zero) };
            below = BddPointer::from_index(self.out.len());
            self.out.push(BddNode::mk_node(var, low, high));
        }
        Some(Letters(Bdd::from_nodes(&self.out).expect("a well-formed diagram")))
    }
}

/// Where [`copy_canonical`] keeps the new index of each node it has copied.
trait NodeIndex {
    fn get(&self, p: u32) -> Option<u32>;
    fn set(&mut self, p: u32, i: u32);
}

/// For node ids below a bound that the copy's work is proportional to.
impl NodeIndex for Vec<u32> {
    fn get(&self, p: u32) -> Option<u32> {
        Some(self[p as usize]).filter(|&i| i != u32::MAX)
    }
    fn set(&mut self, p: u32, i: u32) {
        self[p as usize] = i;
    }
}

/// Copies the diagram below `root` (`node(p)` gives `(var, low, high)`; 0 and 1 are the
/// terminals) in post-order, high edge first, with `index` empty but for the terminals.
fn copy_canonical(
    num_vars: u16,
    root: u32,
    index: &mut impl NodeIndex,
    node: impl Fn(u32) -> (u16, u32, u32),
    (out, stack): (&mut Vec<BddNode>, &mut Vec<(u32, bool)>),
) -> Bdd {
    let zero = BddNode::mk_zero(num_vars);
    let one = BddNode::mk_one(num_vars);
    if root == ZERO {
        return Bdd::from_nodes(&[zero]).expect("the false diagram");
    }
    out.clear();
    out.extend([zero, one]);
    index.set(ZERO, 0);
    index.set(ONE, 1);
    stack.clear();
    stack.push((root, false));
    while let Some((p, expanded)) = stack.pop() {
        if index.get(p).is_some() {
            continue;
        }
        let (var, lo, hi) = node(p);
        if expanded {
            let at = |q: u32| BddPointer::from_index(index.get(q).expect("copied") as usize);
            let n = BddNode::mk_node(BddVariable::from_index(var as usize), at(lo), at(hi));
            index.set(p, out.len() as u32);
            out.push(n);
        } else {
            stack.push((p, true));
            // popped first: the high edge is walked first
            stack.push((lo, false));
            stack.push((hi, false));
        }
    }
    Bdd::from_nodes(out).expect("a well-formed diagram")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_sets_have_equal_diagrams() {
        let n = 5;
        let f = |l: u64| (l & 1 == 1 && l & 4 == 0) || (l >> 3 & 3 == 2) || l == 7;
        let direct = Letters::from_fn(n, f);
        let mut built = Letters::none(n);
        for l in 0..32 {
            if f(l) {
                built = built.or(&Letters::cube(n, 31, l));
            }
        }
        assert_eq!(direct, built);
        let via_not = direct.not().not();
        assert_eq!(via_not, direct);
        let sub = direct.substitute(n, Input::Atom);
        assert_eq!(sub, direct);
        for l in 0..32 {
            assert_eq!(direct.contains(l), f(l), "letter {l}");
        }
        assert_eq!(direct.count(), (0..32).filter(|&l| f(l)).count() as u128);
        assert_eq!(direct.min_letter(), (0..32).find(|&l| f(l)));
    }

    #[test]
    fn exported_diagrams_equal_the_sets_built_here() {
        use crate::automaton::bdd::FALSE;
        let n = 5;
        let mut m = Manager::new();
        let mut export = Export::default();
        for (care, value) in [(0b10110, 0b00100), (0, 0), (0b11111, 0b10101), (1, 0), (16, 16)] {
            let f = m.cube(care, value);
            assert_eq!(
                export.letters(n, &m, f),
                Letters::cube(n, care, value),
                "{care:b} {value:b}"
            );
        }
        // (x0 & !x2) | x3 is not a cube
        let a = m.cube(0b101, 0b001);
        let b = m.literal(3, true);
        let f = m.or(a, b);
        let expect = Letters::from_fn(n, |l| (l & 1 == 1 && l & 4 == 0) || l & 8 != 0);
        assert_eq!(export.letters(n, &m, f), expect);
        assert_eq!(export.letters(n, &m, FALSE), Letters::none(n));
        let g = m.and(f, a);
        assert_eq!(export.letters(n, &m, g), Letters::cube(n, 0b101, 0b001));
    }

    #[test]
    fn counts_and_cubes_over_64_atoms() {
        let all = Letters::all(64);
        assert_eq!(all.count(), 1u128 << 64);
        let c = Letters::cube(64, 1 << 63 | 1, 1 << 63);
        assert_eq!(c.count(), 1u128 << 62);
        assert_eq!(c.min_letter(), Some(1 << 63));
        assert!(c.contains(1 << 63 | 6));
        assert!(!c.contains(1 << 63 | 1));
        assert!(c.contains_cube(1 << 63 | 3, 1 << 63 | 2));
        assert!(!all.not().contains(0));
    }
}
