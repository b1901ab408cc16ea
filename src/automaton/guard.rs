//! Guards: Boolean functions of a task's atoms, as irredundant sums of prime implicants.
//!
//! A letter is a valuation of the atoms, bit i standing for atom i. A [`Cube`] is a conjunction
//! of literals; a [`Guard`] is a disjunction of cubes built from the set of letters it must
//! accept by Quine–McCluskey (all prime implicants), then a cover: essential primes first, then
//! the prime that covers most uncovered letters (ties: fewer literals, then cube order), then
//! every cube that the others already cover is dropped. So no cube can be dropped or widened,
//! and the same letter set always gives the same guard.

use std::collections::HashSet;

/// A conjunction of literals: atom i appears iff bit i of `care` is set, positively iff bit i
/// of `value` is set too.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Cube {
    care: u32,
    value: u32,
}

impl Cube {
    /// The cube with the given care mask and values (bits outside `care` are ignored).
    pub fn new(care: u32, value: u32) -> Cube {
        Cube { care, value: value & care }
    }

    /// The cube `true`.
    pub fn top() -> Cube {
        Cube { care: 0, value: 0 }
    }

    /// Which atoms appear.
    pub fn care(self) -> u32 {
        self.care
    }

    /// The polarity of the atoms that appear.
    pub fn value(self) -> u32 {
        self.value
    }

    /// Whether the letter satisfies the cube.
    pub fn covers(self, letter: u32) -> bool {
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
            if i >= 32 {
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

    /// The order cubes print in: by their literals, atom by atom, positive before negative.
    fn sort_key(self) -> Vec<(usize, bool)> {
        self.literals().map(|(i, pos)| (i, !pos)).collect()
    }
}

/// A disjunction of cubes; no cubes is `false`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Guard {
    cubes: Vec<Cube>,
}

impl Guard {
    /// The guard from its cubes, as given.
    pub fn from_cubes(cubes: Vec<Cube>) -> Guard {
        Guard { cubes }
    }

    /// The irredundant sum of prime implicants of the letters where `accepts[letter]` holds
    /// (`accepts.len()` is 2^atoms).
    pub fn from_letters(accepts: &[bool]) -> Guard {
        let letters: Vec<u32> =
            (0..accepts.len() as u32).filter(|&l| accepts[l as usize]).collect();
        if letters.is_empty() {
            return Guard { cubes: Vec::new() };
        }
        let atoms = accepts.len().trailing_zeros();
        let full = if atoms == 32 { u32::MAX } else { (1u32 << atoms) - 1 };
        let primes = prime_implicants(&letters, full);
        let mut cubes = cover(&letters, &primes);
        cubes.sort_by_cached_key(|c| c.sort_key());
        Guard { cubes }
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
    pub fn covers(&self, letter: u32) -> bool {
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

/// All prime implicants of the function true exactly on `letters`, by iterated merging of
/// cubes that differ in one literal.
fn prime_implicants(letters: &[u32], full: u32) -> Vec<Cube> {
    let mut level: Vec<Cube> = letters.iter().map(|&l| Cube::new(full, l)).collect();
    let mut primes = Vec::new();
    while !level.is_empty() {
        let present: HashSet<Cube> = level.iter().copied().collect();
        let mut merged = HashSet::new();
        let mut next = Vec::new();
        let mut seen = HashSet::new();
        for &c in &level {
            for (i, _) in c.literals() {
                let partner = Cube::new(c.care, c.value ^ 1 << i);
                if present.contains(&partner) {
                    merged.insert(c);
                    merged.insert(partner);
                    let wider = Cube::new(c.care & !(1 << i), c.value);
                    if seen.insert(wider) {
                        next.push(wider);
                    }
                }
            }
        }
        primes.extend(level.iter().copied().filter(|c| !merged.contains(c)));
        level = next;
    }
    primes.sort_by_cached_key(|c| c.sort_key());
    primes
}

/// An irredundant cover of `letters` by `primes` (see the module documentation).
fn cover(letters: &[u32], primes: &[Cube]) -> Vec<Cube> {
    let mut chosen: Vec<usize> = Vec::new();
    let mut covered = vec![false; letters.len()];
    for &l in letters {
        let mut covering = primes.iter().enumerate().filter(|(_, p)| p.covers(l));
        let (first, _) = covering.next().expect("every letter has a prime");
        if covering.next().is_none() && !chosen.contains(&first) {
            chosen.push(first);
        }
    }
    let mark = |chosen: &[usize], covered: &mut [bool]| {
        for (k, &l) in letters.iter().enumerate() {
            covered[k] = chosen.iter().any(|&p| primes[p].covers(l));
        }
    };
    mark(&chosen, &mut covered);
    while covered.iter().any(|c| !c) {
        let gain =
            |p: &Cube| letters.iter().zip(&covered).filter(|(&l, &c)| !c && p.covers(l)).count();
        let best = (0..primes.len())
            .filter(|i| !chosen.contains(i))
            .max_by(|&a, &b| {
                let (pa, pb) = (&primes[a], &primes[b]);
                gain(pa)
                    .cmp(&gain(pb))
                    .then(pb.care.count_ones().cmp(&pa.care.count_ones()))
                    .then(b.cmp(&a))
            })
            .expect("primes cover every letter");
        chosen.push(best);
        mark(&chosen, &mut covered);
    }
    let mut i = chosen.len();
    while i > 0 {
        i -= 1;
        let others: Vec<usize> =
            chosen.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &p)| p).collect();
        if letters
            .iter()
            .all(|&l| !primes[chosen[i]].covers(l) || others.iter().any(|&p| primes[p].covers(l)))
        {
            chosen.remove(i);
        }
    }
    chosen.into_iter().map(|p| primes[p]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        ["A", "B", "C", "D"].iter().map(|s| s.to_string()).collect()
    }

    fn guard(atoms: u32, f: impl Fn(u32) -> bool) -> Guard {
        Guard::from_letters(&(0..1u32 << atoms).map(f).collect::<Vec<_>>())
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
            let g = Guard::from_letters(&accepts);
            for l in 0..8u32 {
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
