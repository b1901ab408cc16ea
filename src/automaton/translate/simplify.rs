//! The simplification of states: obligations implied by others dropped (by signatures of the
//! formulas, then syntactic rules), and each successor state of an expansion simplified.

use super::*;

impl Translator {
    /// The literals of `f` (bit 2i + 1 for atom i negated, 2i for it positive) and whether a
    /// constant (`true`, `false`, `exists`) occurs in it.
    pub(super) fn signature(&mut self, f: &Formula) -> (u128, bool) {
        if let Some(&s) = self.signature_memo.get(&f.addr()) {
            return s;
        }
        let s = match f.node() {
            Node::True | Node::False | Node::Exists => (0, true),
            Node::Lit(l) => (1 << (2 * self.bit[&l.atom] + usize::from(l.negated)), false),
            Node::And(fs) | Node::Or(fs) => fs.iter().fold((0, false), |(l, c), g| {
                let (gl, gc) = self.signature(g);
                (l | gl, c || gc)
            }),
            Node::Next(g) | Node::Eventually(g) => self.signature(g),
            Node::Until(a, b) | Node::Then(a, b) | Node::Window(a, b) => {
                let ((al, ac), (bl, bc)) = (self.signature(a), self.signature(b));
                (al | bl, ac || bc)
            }
        };
        self.keep_alive.push(f.clone());
        self.signature_memo.insert(f.addr(), s);
        s
    }

    /// Whether obligation `a` implies obligation `b` by [`syntactically_implies`]; checked
    /// between the first [`MAX_IMPLICATION_CHECKS`] obligations, other than `exists` and the
    /// windows (memoised by `syntactically_implies`).
    ///
    /// Every rule ends where a part of `a` equals a part of `b`, or at a constant, so two
    /// obligations without a common literal or a constant imply nothing of each other.
    ///
    /// [`syntactically_implies`]: Self::syntactically_implies
    pub(super) fn obligation_implies(&mut self, a: u32, b: u32) -> bool {
        if a == b
            || a.max(b) as usize > MAX_IMPLICATION_CHECKS
            || a == self.exists
            || b == self.exists
        {
            return false;
        }
        let ((la, ca), (lb, cb)) = (self.signatures[a as usize], self.signatures[b as usize]);
        if la & lb == 0 && !ca && !cb {
            return false;
        }
        match (&self.obligations[a as usize], &self.obligations[b as usize]) {
            (Obligation::Formula(f), Obligation::Formula(g)) => {
                let (f, g) = (f.clone(), g.clone());
                self.syntactically_implies(&f, &g)
            }
            _ => false,
        }
    }

    /// Whether f implies g at every position, by sound syntactic rules (Spot's, in part).
    pub(super) fn syntactically_implies(&mut self, f: &Formula, g: &Formula) -> bool {
        if f == g {
            return true;
        }
        let key = (f.addr(), g.addr());
        if let Some(&r) = self.implication_memo.get(&key) {
            return r;
        }
        let r = self.implies_by_rules(f, g);
        self.implication_memo.insert(key, r);
        r
    }

    pub(super) fn implies_by_rules(&mut self, f: &Formula, g: &Formula) -> bool {
        match g.node() {
            Node::True => return true,
            Node::Or(gs) if gs.iter().any(|h| self.syntactically_implies(f, h)) => return true,
            Node::And(gs) if gs.iter().all(|h| self.syntactically_implies(f, h)) => return true,
            Node::Eventually(h) if self.syntactically_implies(f, h) => return true,
            Node::Until(_, b) if self.syntactically_implies(f, b) => return true,
            _ => {}
        }
        match (f.node(), g.node()) {
            (Node::False, _) => true,
            (Node::And(fs), _) => fs.iter().any(|h| self.syntactically_implies(h, g)),
            (Node::Or(fs), _) => fs.iter().all(|h| self.syntactically_implies(h, g)),
            // F h ⇒ F k when h ⇒ F k
            (Node::Eventually(h), Node::Eventually(_)) => self.syntactically_implies(h, g),
            (Node::Until(a, b), _) => {
                let pairwise = match g.node() {
                    Node::Until(c, d) => {
                        self.syntactically_implies(a, c) && self.syntactically_implies(b, d)
                    }
                    _ => false,
                };
                // a U b ⇒ F k when b ⇒ F k; and a U b holds a or b now
                pairwise
                    || (matches!(g.node(), Node::Eventually(_)) && self.syntactically_implies(b, g))
                    || (self.syntactically_implies(a, g) && self.syntactically_implies(b, g))
            }
            (Node::Next(h), Node::Next(k)) => self.syntactically_implies(h, k),
            (Node::Next(h), Node::Eventually(_)) => self.syntactically_implies(h, g),
            _ => false,
        }
    }

    /// A state simplified by the implications between its obligations (o ⇒ o'): o is dropped
    /// where it stands in a disjunction with o' (the state does not depend on o once o'
    /// holds), and o' where it stands in a conjunction with o (the state does not depend on o'
    /// once o fails), until neither applies. On the assignments real trajectories give (where an
    /// obligation holds, all it implies holds too) nothing changes, so the result means the
    /// same: `F (a & F b) | F b` becomes `F b`, `a U (b U c) | b U c` becomes `a U (b U c)`.
    pub(super) fn simplify(&mut self, state: u32) -> u32 {
        if let Some(&s) = self.simplified.get(&state) {
            return s;
        }
        let initial = self.obligations_of(state);
        let k = initial.len();
        // whether each pair of the state's obligations is implied, found when a rule first
        // needs it (the support only shrinks)
        let mut implied: Vec<Option<bool>> = vec![None; k * k];
        let mut support = initial.clone();
        // where each obligation of the support is in `initial`
        let mut at: Vec<usize> = (0..k).collect();
        let mut s = state;
        'again: loop {
            for x in 0..support.len() {
                for y in 0..support.len() {
                    let (a, b) = (support[x], support[y]);
                    let known = &mut implied[at[x] * k + at[y]];
                    if !*known.get_or_insert_with(|| self.obligation_implies(a, b)) {
                        continue;
                    }
                    let (va, vb) = (self.var(a), self.var(b));
                    // the pairs sorted by variable, as `restrict` wants them
                    let pair = |x: bool, y: bool| {
                        if va < vb {
                            [(va, x), (vb, y)]
                        } else {
                            [(vb, y), (va, x)]
                        }
                    };
                    let s01 = self.bdd.restrict(s, &pair(false, true));
                    let next = if self.bdd.restrict(s, &pair(true, true)) == s01 {
                        self.bdd.restrict(s, &[(va, false)])
                    } else if self.bdd.restrict(s, &pair(false, false)) == s01 {
                        self.bdd.restrict(s, &[(vb, true)])
                    } else {
                        continue;
                    };
                    // from here on the walk is the one `next` itself is simplified by
                    if let Some(&done) = self.simplified.get(&next) {
                        s = done;
                        break 'again;
                    }
                    s = next;
                    support = self.obligations_of(s);
                    let mut i = 0;
                    at.clear();
                    for &o in &support {
                        i += initial[i..].partition_point(|&p| p < o);
                        at.push(i);
                    }
                    continue 'again;
                }
            }
            break;
        }
        self.simplified.insert(state, s);
        s
    }

    /// The obligations a state depends on, in increasing order.
    pub(super) fn obligations_of(&mut self, state: u32) -> Vec<u32> {
        let mut support = self.bdd.support(state);
        support.iter_mut().for_each(|v| *v -= self.atoms as u32);
        support
    }

    /// The BDD variable of obligation k.
    pub(super) fn var(&self, k: u32) -> u32 {
        (self.atoms + k as usize) as u32
    }

    /// An expansion whose successor states are each [simplified](Self::simplify): the
    /// atoms' part of the diagram rebuilt over the simplified cuts, in one pass.
    pub(super) fn simplify_successors(&mut self, expansion: u32) -> u32 {
        let n = self.atoms as u32;
        let mut place = std::mem::take(&mut self.place);
        let (mut order, mut image) = std::mem::take(&mut self.successors_scratch);
        self.bdd.post_order(expansion, |m, p| m.var(p) >= n, &mut place, &mut order);
        image.clear();
        for &p in &order {
            let (var, low, high) = (self.bdd.var(p), self.bdd.low(p), self.bdd.high(p));
            let node = if var >= n {
                self.simplify(p)
            } else {
                let image_of = |q: u32| image[place.get(q).expect("placed") as usize];
                let (low, high) = (image_of(low), image_of(high));
                self.bdd.mk(var, low, high)
            };
            image.push(node);
        }
        self.place = place;
        let root = *image.last().expect("the expansion comes last");
        self.successors_scratch = (order, image);
        root
    }
}
