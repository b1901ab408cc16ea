//! The letter classes of an expansion: its diagram cut where the atoms end, each cut (a
//! successor state) with the letters that lead to it, memoised per node for the whole
//! translation ([`Classes`]).

use super::*;

/// The letter classes of every atoms' node that [`Translator::classes`] has met, kept for the
/// whole translation: a node's classes depend on the node alone, and the expansions of
/// different states share most of their nodes.
///
/// A node's list holds each cut below it (by number) with the class of letters that lead from
/// the node to that cut, in the order a walk from the node (high edge first) meets the cuts.
#[derive(Default)]
pub(super) struct Classes {
    /// Each listed node's list, as an index into `spans` (a cut's list is itself, with the
    /// class `true`).
    pub(super) listed: NodeMap,
    /// The lists' ranges in `entries`.
    pub(super) spans: Vec<(u32, u32)>,
    /// (cut number, class) pairs of all lists.
    pub(super) entries: Vec<(u32, u32)>,
    /// The cuts by number.
    pub(super) cuts: Vec<u32>,
    /// Each cut's number, by node (`u32::MAX` for the nodes that are not numbered cuts).
    pub(super) cut_of: Vec<u32>,
    /// Per cut number, the merge that last wrote it (see `merge`) and the class it wrote.
    pub(super) slot: Vec<(u32, u32)>,
    /// Counts the merges, two a merge.
    pub(super) stamp: u32,
    /// The nodes of the expansion at hand, children first.
    pub(super) order: Vec<u32>,
    /// Per cut number, the walk over paths that last met it (by its `stamp`).
    pub(super) met: Vec<u32>,
    /// The stack of the walk over paths: (node, the path's letters as a cube).
    pub(super) paths: Vec<(u32, u64, u64)>,
}

impl Translator {
    /// The letter classes of an expansion, each with its successor state: the diagram cut
    /// where the atoms end. The cuts are taken in the order a walk from the root (high edge
    /// first) meets them; each cut's class is the atoms' part of the diagram with that cut as
    /// `true` and every other as `false`. Each atoms' node's classes are built once, from its
    /// children's (see [`Classes`]), so the work follows the classes' diagrams, and the nodes
    /// that states share are paid for once.
    pub(super) fn classes(&mut self, expansion: u32) -> Vec<(u32, u32)> {
        if self.bdd.var(expansion) >= self.atoms as u32 {
            return vec![(TRUE, expansion)];
        }
        let mut numbered = Vec::new();
        self.numbered_classes(expansion, &mut numbered);
        numbered
            .into_iter()
            .map(|(cut, class)| (self.bdd.diagram(class), self.classes.cuts[cut as usize]))
            .collect()
    }

    /// [`classes`](Self::classes) into `out`, as (cut number, class) pairs (see [`Classes`]).
    pub(super) fn numbered_classes(&mut self, expansion: u32, out: &mut Vec<(u32, Label)>) {
        if self.classes.listed.get(expansion).is_none() && self.classes_by_paths(expansion, out) {
            return;
        }
        let n = self.atoms as u32;
        let c = &mut self.classes;
        // (an expansion that is itself a cut is the one leaf of its walk, and gets numbered)
        if c.listed.get(expansion).is_none() {
            let is_leaf = |m: &Manager, p: u32| m.var(p) >= n || c.listed.get(p).is_some();
            let mut order = std::mem::take(&mut c.order);
            self.bdd.post_order(expansion, is_leaf, &mut self.place, &mut order);
            for &p in &order {
                if c.listed.get(p).is_some() {
                    continue;
                }
                if self.bdd.var(p) >= n {
                    let _ = c.number(p);
                } else {
                    c.merge(&mut self.bdd, p);
                }
            }
            c.order = order;
        }
        out.clear();
        out.extend(
            c.entries[c.span(expansion)].iter().map(|&(cut, f)| (cut, Label::diagram_of(f))),
        );
    }

    /// [`numbered_classes`](Self::numbered_classes) by a walk over the paths from `expansion`
    /// to its cuts, high edge first, each path's letters a cube, when no two paths meet the
    /// same cut (the diagram above the cuts is a tree, as a conjunction of independent
    /// obligations makes it). Then nothing is kept for the nodes on the way, and no node is
    /// made for a class. Gives up, returning false, at the first cut met twice (where paths
    /// join, the lists of [`Classes`] share the work).
    pub(super) fn classes_by_paths(&mut self, expansion: u32, out: &mut Vec<(u32, Label)>) -> bool {
        let n = self.atoms as u32;
        let c = &mut self.classes;
        out.clear();
        c.stamp += 2;
        let stamp = c.stamp;
        let mut stack = std::mem::take(&mut c.paths);
        stack.push((expansion, 0, 0));
        while let Some((p, care, value)) = stack.pop() {
            let (var, low, high) = (self.bdd.var(p), self.bdd.low(p), self.bdd.high(p));
            if var < n {
                let bit = 1u64 << var;
                stack.push((low, care | bit, value));
                stack.push((high, care | bit, value | bit));
                continue;
            }
            let cut = match c.cut_of.get(p as usize) {
                Some(&cut) if cut != u32::MAX => cut,
                _ => c.number(p),
            };
            if c.met[cut as usize] == stamp {
                stack.clear();
                c.paths = stack;
                out.clear();
                return false;
            }
            c.met[cut as usize] = stamp;
            out.push((cut, Label::cube(care, value)));
        }
        c.paths = stack;
        true
    }
}

impl Classes {
    /// Lists node `p`, whose children are listed or numbered cuts: the cuts of its high child
    /// in their order, then those of its low child not already met.
    pub(super) fn merge(&mut self, bdd: &mut Manager, p: u32) {
        let (var, low, high) = (bdd.var(p), bdd.low(p), bdd.high(p));
        self.stamp += 2;
        let (written, taken) = (self.stamp, self.stamp + 1);
        let (low, high) = (self.span(low), self.span(high));
        for k in low.clone() {
            let (cut, class) = self.entries[k];
            self.slot[cut as usize] = (written, class);
        }
        let start = self.entries.len() as u32;
        for k in high {
            let (cut, class) = self.entries[k];
            let slot = &mut self.slot[cut as usize];
            let from_low = if slot.0 == written {
                slot.0 = taken;
                slot.1
            } else {
                FALSE
            };
            let class = bdd.mk(var, from_low, class);
            self.entries.push((cut, class));
        }
        for k in low {
            let (cut, class) = self.entries[k];
            if self.slot[cut as usize].0 == written {
                let class = bdd.mk(var, class, FALSE);
                self.entries.push((cut, class));
            }
        }
        self.close(p, start);
    }

    /// Lists cut `p`, and gives its number: its one class, of every letter, leads to itself.
    pub(super) fn number(&mut self, p: u32) -> u32 {
        let number = self.cuts.len() as u32;
        if self.cut_of.len() <= p as usize {
            self.cut_of.resize(p as usize + 1, u32::MAX);
        }
        self.cut_of[p as usize] = number;
        self.cuts.push(p);
        self.slot.push((0, FALSE));
        self.met.push(0);
        let start = self.entries.len() as u32;
        self.entries.push((number, TRUE));
        self.close(p, start);
        number
    }

    /// Makes the entries from `start` on the list of `p`.
    pub(super) fn close(&mut self, p: u32, start: u32) {
        self.listed.insert(p, self.spans.len() as u32);
        self.spans.push((start, self.entries.len() as u32));
    }

    /// The range of `entries` that holds the list of `q`.
    pub(super) fn span(&self, q: u32) -> std::ops::Range<usize> {
        let (from, to) = self.spans[self.listed.get(q).expect("listed") as usize];
        from as usize..to as usize
    }
}
