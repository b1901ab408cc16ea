//! Guards: Boolean functions of a task's atoms, as irredundant sums of prime implicants.
//!
//! A letter is a valuation of the atoms, bit i standing for atom i. A [`Cube`] is a conjunction
//! of literals; a [`Guard`] is a disjunction of cubes built from the set of letters it must
//! accept (a [`Letters`] diagram): all prime implicants, computed on the diagram (Coudert and
//! Madre's recursion: a prime either avoids the top variable, and is then a prime of the
//! conjunction of both cofactors, or is a prime of one cofactor that the other does not
//! contain), then a cover: essential primes first (in the order of the smallest letter each
//! alone covers), then the prime that covers most uncovered letters (ties: fewer literals, then
//! cube order), then every cube that the others already cover is dropped. So no cube can be
//! dropped or widened, and the same letter set always gives the same guard. Letter counts are
//! taken on the diagram, so nothing is enumerated. A function with more than [`MAX_PRIMES`]
//! primes gets Minato and Morreale's irredundant cover instead, each cube widened to a prime.

use rustc_hash::FxHashMap;
use smallvec::{smallvec, SmallVec};

use super::bdd::{Label, Manager, FALSE, TRUE};
use super::letters::Letters;

/// The most prime implicants enumerated for one guard before the cover falls back to
/// Minato–Morreale's irredundant sum of products.
pub const MAX_PRIMES: usize = 256;

/// A conjunction of literals: atom i appears iff bit i of `care` is set, positively iff bit i
/// of `value` is set too.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Cube {
    care: u64,
    value: u64,
}

impl Cube {
    /// The cube with the given care mask and values (bits outside `care` are ignored).
    pub fn new(care: u64, value: u64) -> Cube {
        Cube { care, value: value & care }
    }

    /// The cube `true`.
    pub fn top() -> Cube {
        Cube { care: 0, value: 0 }
    }

    /// Which atoms appear.
    pub fn care(self) -> u64 {
        self.care
    }

    /// The polarity of the atoms that appear.
    pub fn value(self) -> u64 {
        self.value
    }

    /// Whether the letter satisfies the cube.
    pub fn covers(self, letter: u64) -> bool {
        letter & self.care == self.value
    }

    /// The literals, by atom index: (atom, positive).
    pub fn literals(self) -> impl Iterator<Item = (usize, bool)> {
        let mut care = self.care;
        std::iter::from_fn(move || {
            (care != 0).then(|| {
                let i = care.trailing_zeros();
                care &= care - 1;
                (i as usize, self.value >> i & 1 == 1)
            })
        })
    }

    /// `A & !B`, or `true`.
    pub fn text(self, names: &[String]) -> String {
        Guard::from_cubes(vec![self]).text(names)
    }

    /// The cube as a pattern over `atoms` atoms: character i is `1`, `0` or `-` for atom i.
    pub fn pattern(self, atoms: usize) -> String {
        (0..atoms)
            .map(|i| match (self.care >> i & 1, self.value >> i & 1) {
                (0, _) => '-',
                (_, 1) => '1',
                _ => '0',
            })
            .collect()
    }

    /// Reads a [`pattern`](Self::pattern).
    pub fn from_pattern(pattern: &str) -> Option<Cube> {
        let mut cube = Cube::top();
        for (i, c) in pattern.chars().enumerate() {
            if i >= 64 {
                return None;
            }
            match c {
                '1' => cube = Cube::new(cube.care | 1 << i, cube.value | 1 << i),
                '0' => cube = Cube::new(cube.care | 1 << i, cube.value),
                '-' => {}
                _ => return None,
            }
        }
        Some(cube)
    }

    /// The cube's letters over `atoms` atoms.
    pub fn letters(self, atoms: usize) -> Letters {
        Letters::cube(atoms, self.care, self.value)
    }

    /// The order cubes print in: by their literals, atom by atom, positive before negative.
    fn print_order(&self, other: &Cube) -> std::cmp::Ordering {
        let key = |(i, positive): (usize, bool)| (i, !positive);
        self.literals().map(key).cmp(other.literals().map(key))
    }
}

/// A disjunction of cubes; no cubes is `false`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Guard {
    /// Most guards of most automata are one cube: it is kept in place.
    cubes: SmallVec<[Cube; 1]>,
}

impl Guard {
    /// The guard from its cubes, as given.
    pub fn from_cubes(cubes: Vec<Cube>) -> Guard {
        Guard { cubes: SmallVec::from_vec(cubes) }
    }

    /// The irredundant sum of prime implicants of `letters` (see the module documentation).
    /// For many sets over the same atoms, [`Guards`] shares the work.
    pub fn from_letters(letters: &Letters) -> Guard {
        Guards::new(letters.atoms()).guard(letters)
    }

    /// The letters over `atoms` atoms that satisfy the guard.
    pub fn letters(&self, atoms: usize) -> Letters {
        self.cubes.iter().fold(Letters::none(atoms), |acc, c| acc.or(&c.letters(atoms)))
    }

    /// The guard of the one cube (`care`, `value`).
    fn of_cube(care: u64, value: u64) -> Guard {
        Guard { cubes: smallvec![Cube::new(care, value)] }
    }

    /// The guard's letters, as a diagram of `bdd` (variable i atom i).
    pub(crate) fn diagram(&self, bdd: &mut Manager) -> u32 {
        self.cubes.iter().fold(FALSE, |f, c| {
            let c = bdd.cube(c.care, c.value);
            bdd.or(f, c)
        })
    }

    /// The cubes, in print order.
    pub fn cubes(&self) -> &[Cube] {
        &self.cubes
    }

    /// Whether no letter satisfies the guard.
    pub fn is_false(&self) -> bool {
        self.cubes.is_empty()
    }

    /// Whether the letter satisfies the guard.
    pub fn covers(&self, letter: u64) -> bool {
        self.cubes.iter().any(|c| c.covers(letter))
    }

    /// `A & !B | C`, `true` or `false`.
    pub fn text(&self, names: &[String]) -> String {
        self.write(names, &GuardSyntax::TLC)
    }

    /// The guard in another tool's syntax.
    pub fn write(&self, names: &[String], syntax: &GuardSyntax) -> String {
        if self.cubes.is_empty() {
            return syntax.bottom.to_string();
        }
        let cubes: Vec<String> = self
            .cubes
            .iter()
            .map(|c| {
                let lits: Vec<String> =
                    c.literals()
                        .map(|(i, pos)| {
                            if pos {
                                names[i].clone()
                            } else {
                                format!("{}{}", syntax.not, names[i])
                            }
                        })
                        .collect();
                let body =
                    if lits.is_empty() { syntax.top.to_string() } else { lits.join(syntax.and) };
                format!("{}{body}{}", syntax.open, syntax.close)
            })
            .collect();
        cubes.join(syntax.or)
    }
}

/// How a tool writes guards (sums of cubes).
#[derive(Clone, Copy, Debug)]
pub struct GuardSyntax {
    /// Between the literals of a cube.
    pub and: &'static str,
    /// Between cubes.
    pub or: &'static str,
    /// Before a negated atom.
    pub not: &'static str,
    /// The cube with no literal.
    pub top: &'static str,
    /// The guard with no cube.
    pub bottom: &'static str,
    /// Around each cube.
    pub open: &'static str,
    /// Around each cube.
    pub close: &'static str,
}

impl GuardSyntax {
    /// tlc's: `A & !B | C`.
    pub const TLC: GuardSyntax = GuardSyntax {
        and: " & ",
        or: " | ",
        not: "!",
        top: "true",
        bottom: "false",
        open: "",
        close: "",
    };
    /// HOA labels over AP indices: `0&!1 | 2`.
    pub const HOA: GuardSyntax =
        GuardSyntax { and: "&", or: " | ", not: "!", top: "t", bottom: "f", open: "", close: "" };
    /// Spin (Lomap): `(A && !B) || (C)`.
    pub const SPIN: GuardSyntax = GuardSyntax {
        and: " && ",
        or: " || ",
        not: "!",
        top: "1",
        bottom: "(0)",
        open: "(",
        close: ")",
    };
    /// The reward_machines project's DNF: `a&!b|c`.
    pub const REWARD_MACHINE: GuardSyntax = GuardSyntax {
        and: "&",
        or: "|",
        not: "!",
        top: "True",
        bottom: "False",
        open: "",
        close: "",
    };
}

type Primes = std::rc::Rc<Vec<Cube>>;

/// Guards of many letter sets over the same atoms: the sets' diagrams share one
/// [`Manager`], and the prime implicants of every sub-function met are kept, so the guards of an
/// automaton's edges share their work.
pub struct Guards {
    atoms: u32,
    bdd: Manager,
    primes: FxHashMap<u32, Option<Primes>>,
}

impl Guards {
    /// Guards over `atoms` atoms.
    pub fn new(atoms: usize) -> Guards {
        Guards::with_manager(atoms, Manager::new())
    }

    /// Guards of diagrams of `bdd`.
    pub(crate) fn with_manager(atoms: usize, bdd: Manager) -> Guards {
        Guards { atoms: atoms as u32, bdd, primes: FxHashMap::default() }
    }

    /// The guard of `letters` (over the atoms given to [`new`](Self::new)): the same as
    /// [`Guard::from_letters`].
    pub fn guard(&mut self, letters: &Letters) -> Guard {
        debug_assert_eq!(letters.atoms(), self.atoms as usize);
        let f = letters.to_manager(&mut self.bdd);
        self.guard_of(f)
    }

    /// The guard of diagram `f` of the manager given to [`with_manager`](Self::with_manager).
    pub(crate) fn guard_of(&mut self, f: u32) -> Guard {
        if f == FALSE {
            return Guard { cubes: SmallVec::new() };
        }
        match self.bdd.as_cube(f) {
            Some((care, value)) => Guard::of_cube(care, value),
            None => self.general(f),
        }
    }

    /// The guard of label `l` of the manager given to [`with_manager`](Self::with_manager).
    pub(crate) fn guard_of_label(&mut self, l: Label) -> Guard {
        match l.as_cube() {
            Some((care, value)) => Guard::of_cube(care, value),
            None => {
                let f = self.bdd.diagram(l);
                self.guard_of(f)
            }
        }
    }

    fn general(&mut self, f: u32) -> Guard {
        let mut cubes = match self.primes(f) {
            Some(primes) => {
                let mut primes = primes.to_vec();
                primes.sort_by(Cube::print_order);
                self.cover(f, &primes)
            }
            None => self.irredundant_primes(f),
        };
        cubes.sort_by(Cube::print_order);
        Guard { cubes: SmallVec::from_vec(cubes) }
    }

    /// All prime implicants of `f`, or `None` past [`MAX_PRIMES`].
    fn primes(&mut self, f: u32) -> Option<Primes> {
        if f == FALSE {
            return Some(Primes::default());
        }
        if f == TRUE {
            return Some(Primes::new(vec![Cube::top()]));
        }
        if let Some(p) = self.primes.get(&f) {
            return p.clone();
        }
        let (x, f0, f1) = (self.bdd.var(f), self.bdd.low(f), self.bdd.high(f));
        let result = (|| {
            let both = self.bdd.and(f0, f1);
            let both = self.primes(both)?;
            let mut out: Vec<Cube> = both.to_vec();
            for (cofactor, other, value) in [(f0, f1, 0u64), (f1, f0, 1u64)] {
                for p in self.primes(cofactor)?.iter() {
                    super::limits::poll();
                    if !self.bdd.contains_cube(other, p.care, p.value) {
                        out.push(Cube::new(p.care | 1 << x, p.value | value << x));
                    }
                }
                if out.len() > MAX_PRIMES {
                    return None;
                }
            }
            Some(Primes::new(out))
        })();
        self.primes.insert(f, result.clone());
        result
    }

    /// The unions of all but one of `sets`, for each one.
    fn unions_of_others(&mut self, sets: &[u32]) -> Vec<u32> {
        let mut before = vec![FALSE];
        for &s in sets {
            let last = self.bdd.or(*before.last().expect("starts with one"), s);
            before.push(last);
        }
        let mut after = FALSE;
        let mut out = vec![FALSE; sets.len()];
        for i in (0..sets.len()).rev() {
            out[i] = self.bdd.or(before[i], after);
            after = self.bdd.or(after, sets[i]);
        }
        out
    }

    /// An irredundant cover of `f` by `primes` (see the module documentation).
    fn cover(&mut self, f: u32, primes: &[Cube]) -> Vec<Cube> {
        if primes.len() <= ESSENTIAL_CHECK && all_essential(primes) {
            // the cover below would choose them all, and drop none
            return primes.to_vec();
        }
        let sets: Vec<u32> = primes.iter().map(|p| self.bdd.cube(p.care, p.value)).collect();
        let others = self.unions_of_others(&sets);
        let mut essential: Vec<(u64, usize)> = (0..primes.len())
            .filter_map(|i| {
                let alone = self.bdd.and_not(sets[i], others[i]);
                self.bdd.min_letter(alone).map(|l| (l, i))
            })
            .collect();
        essential.sort_unstable();
        let mut chosen: Vec<usize> = essential.into_iter().map(|(_, i)| i).collect();
        let mut covered = FALSE;
        for &i in &chosen {
            covered = self.bdd.or(covered, sets[i]);
        }
        while self.bdd.and_not(f, covered) != FALSE {
            let mut best: Option<(u128, usize)> = None;
            for i in (0..primes.len()).filter(|i| !chosen.contains(i)) {
                let gain = self.bdd.and_not(sets[i], covered);
                let gain = self.bdd.count(gain, self.atoms);
                // most letters gained, then fewer literals, then the earlier prime
                let better = match best {
                    None => true,
                    Some((g, b)) => gain
                        .cmp(&g)
                        .then(primes[b].care.count_ones().cmp(&primes[i].care.count_ones()))
                        .then(b.cmp(&i))
                        .is_gt(),
                };
                if better {
                    best = Some((gain, i));
                }
            }
            let best = best.expect("primes cover every letter").1;
            covered = self.bdd.or(covered, sets[best]);
            chosen.push(best);
        }
        drop_redundant(chosen.into_iter().map(|i| primes[i]).collect())
    }

    /// Minato and Morreale's irredundant sum of products of `f`, each cube widened to a prime.
    fn irredundant_primes(&mut self, f: u32) -> Vec<Cube> {
        let (cubes, _) = self.isop(f, f);
        let primes = cubes
            .into_iter()
            .map(|mut c| {
                for (i, _) in c.literals() {
                    let wider = Cube::new(c.care & !(1 << i), c.value);
                    if self.bdd.contains_cube(f, wider.care, wider.value) {
                        c = wider;
                    }
                }
                c
            })
            .collect();
        drop_redundant(primes)
    }

    /// An irredundant sum of products between `lower` and `upper`, and the function it
    /// computes.
    fn isop(&mut self, lower: u32, upper: u32) -> (Vec<Cube>, u32) {
        // (the operations below are mostly cached: the deadline is polled here too)
        super::limits::poll();
        if lower == FALSE {
            return (Vec::new(), FALSE);
        }
        if upper == TRUE {
            return (vec![Cube::top()], TRUE);
        }
        let x = self.bdd.var(lower).min(self.bdd.var(upper));
        let cofactors = |m: &Manager, f: u32| {
            if m.var(f) == x {
                (m.low(f), m.high(f))
            } else {
                (f, f)
            }
        };
        let (l0, l1) = cofactors(&self.bdd, lower);
        let (u0, u1) = cofactors(&self.bdd, upper);
        let below0 = self.bdd.and_not(l0, u1);
        let (c0, f0) = self.isop(below0, u0);
        let below1 = self.bdd.and_not(l1, u0);
        let (c1, f1) = self.isop(below1, u1);
        let rest0 = self.bdd.and_not(l0, f0);
        let rest1 = self.bdd.and_not(l1, f1);
        let rest = self.bdd.or(rest0, rest1);
        let both = self.bdd.and(u0, u1);
        let (cs, fs) = self.isop(rest, both);
        let split = self.bdd.mk(x, f0, f1);
        let computed = self.bdd.or(split, fs);
        let mut cubes: Vec<Cube> =
            c0.into_iter().map(|c| Cube::new(c.care | 1 << x, c.value)).collect();
        cubes.extend(c1.into_iter().map(|c| Cube::new(c.care | 1 << x, c.value | 1 << x)));
        cubes.extend(cs);
        (cubes, computed)
    }
}

/// Up to this many primes, [`all_essential`] is tried (on the cubes, without diagrams) before
/// the cover is computed.
const ESSENTIAL_CHECK: usize = 32;

/// Whether no cube is covered by the others.
fn all_essential(cubes: &[Cube]) -> bool {
    let mut others = Vec::with_capacity(cubes.len());
    (0..cubes.len()).all(|i| !covered_by_the_others(cubes, i, &mut others))
}

/// Whether the cubes other than `cubes[i]` cover it (`others` is scratch space).
fn covered_by_the_others(cubes: &[Cube], i: usize, others: &mut Vec<Cube>) -> bool {
    others.clear();
    others.extend(cubes.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &d)| d));
    covers_cube(others, cubes[i])
}

/// Drops, from the last to the first, every cube that the others cover (the cubes before it,
/// and those after it that were kept).
fn drop_redundant(mut cubes: Vec<Cube>) -> Vec<Cube> {
    let mut i = cubes.len();
    let mut rest = Vec::with_capacity(cubes.len());
    while i > 0 {
        i -= 1;
        super::limits::poll();
        if covered_by_the_others(&cubes, i, &mut rest) {
            cubes.remove(i);
        }
    }
    cubes
}

/// Whether the union of `cubes` contains cube `c`: the cubes that meet `c`, with `c`'s
/// literals removed, must cover every letter.
fn covers_cube(cubes: &[Cube], c: Cube) -> bool {
    let within: Vec<Cube> = cubes
        .iter()
        .filter(|d| (d.value ^ c.value) & d.care & c.care == 0)
        .map(|d| Cube { care: d.care & !c.care, value: d.value & !c.care })
        .collect();
    tautology(&within)
}

/// Whether a sum of cubes is `true`: by Shannon expansion on the variable most cubes read,
/// with the unate shortcut (a sum in which no variable appears in both polarities is `true`
/// only if it holds the empty cube).
fn tautology(cubes: &[Cube]) -> bool {
    super::limits::poll();
    if cubes.iter().any(|c| c.care == 0) {
        return true;
    }
    if cubes.is_empty() {
        return false;
    }
    let (mut pos, mut neg) = (0u64, 0u64);
    for c in cubes.iter() {
        pos |= c.care & c.value;
        neg |= c.care & !c.value;
    }
    let binate = pos & neg;
    if binate == 0 {
        return false;
    }
    let mut best = (0usize, 0u32);
    let mut rest = binate;
    while rest != 0 {
        let v = rest.trailing_zeros();
        rest &= rest - 1;
        let n = cubes.iter().filter(|c| c.care >> v & 1 == 1).count();
        if n > best.0 {
            best = (n, v);
        }
    }
    let bit = 1u64 << best.1;
    [0u64, bit].iter().all(|&value| {
        let half: Vec<Cube> = cubes
            .iter()
            .filter(|c| c.care & bit == 0 || c.value & bit == value)
            .map(|c| Cube { care: c.care & !bit, value: c.value & !bit })
            .collect();
        tautology(&half)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        ["A", "B", "C", "D"].iter().map(|s| s.to_string()).collect()
    }

    fn guard(atoms: usize, f: impl Fn(u64) -> bool) -> Guard {
        Guard::from_letters(&Letters::from_fn(atoms, f))
    }

    #[test]
    fn simple_functions() {
        let n = names();
        assert_eq!(guard(2, |_| true).text(&n), "true");
        assert_eq!(guard(2, |_| false).text(&n), "false");
        assert_eq!(guard(2, |l| l & 1 == 1).text(&n), "A");
        assert_eq!(guard(2, |l| l & 1 == 1 && l & 2 == 0).text(&n), "A & !B");
        // (C & !D) | (C & D) is C
        assert_eq!(guard(4, |l| l & 4 != 0).text(&n), "C");
        assert_eq!(guard(3, |l| l & 1 != 0 || l & 4 != 0).text(&n), "A | C");
        // xor has two primes, both essential
        assert_eq!(guard(2, |l| (l & 1) != (l >> 1 & 1)).text(&n), "A & !B | !A & B");
    }

    #[test]
    fn covers_are_exact_prime_and_irredundant() {
        // every function of 3 atoms
        for f in 0u32..256 {
            let accepts: Vec<bool> = (0..8).map(|l| f >> l & 1 == 1).collect();
            let g = guard(3, |l| accepts[l as usize]);
            for l in 0..8u64 {
                assert_eq!(g.covers(l), accepts[l as usize], "function {f:08b}, letter {l}");
            }
            for (i, c) in g.cubes().iter().enumerate() {
                // prime: dropping any literal covers a letter outside the function
                for (a, _) in c.literals() {
                    let wider = Cube::new(c.care() & !(1 << a), c.value());
                    assert!((0..8).any(|l| wider.covers(l) && !accepts[l as usize]), "{f:08b}");
                }
                // irredundant: some letter is covered by this cube alone
                assert!(
                    (0..8).any(|l| c.covers(l)
                        && g.cubes().iter().enumerate().all(|(j, d)| j == i || !d.covers(l))),
                    "{f:08b}"
                );
            }
        }
    }

    #[test]
    fn patterns_round_trip() {
        let c = Cube::new(0b101, 0b001);
        assert_eq!(c.pattern(3), "1-0");
        assert_eq!(Cube::from_pattern("1-0"), Some(c));
        assert_eq!(Cube::from_pattern("1x0"), None);
    }
}
