//! Unit tests of the augmented MDP: ρ of the step's guards against the plain definition,
//! remembered steps against the same steps computed in full.

use proptest::prelude::*;

use super::*;
use crate::artifact::Artifact;
use crate::automaton::{Cube, Guard, Monitor, DEFAULT_MAX_STATES};
use crate::logic::PredId;
use crate::logic::VarId;
use crate::runtime::env::grid::{Grid, ACTIONS};
use crate::span::Source;

/// ρ of a guard as the paper defines it, written plainly: the max over cubes of the min
/// over literals, the first of equals attaining it.
fn reference(guard: &Guard, rho: &[f64], rho_max: f64) -> (f64, Option<Literal>) {
    let mut best: Option<(f64, Option<Literal>)> = None;
    for cube in guard.cubes() {
        let mut min = (rho_max, None);
        for (p, positive) in cube.literals() {
            let r = if positive { rho[p] } else { -rho[p] };
            if r < min.0 {
                min = (r, Some((PredId(p as u32), positive)));
            }
        }
        if best.is_none_or(|b| min.0 > b.0) {
            best = Some(min);
        }
    }
    best.unwrap_or((-rho_max, None))
}

proptest! {
    /// The guard as a step reads it gives the value and the witness of the plain
    /// definition, on guards of one-literal cubes and on any others, with ties, zeros of
    /// both signs and values at ρ_max.
    #[test]
    fn dense_guards_agree_with_the_definition(
        cubes in prop::collection::vec((0u64..64, 0u64..64), 0..6),
        singles in any::<bool>(),
        rho in prop::collection::vec(
            prop_oneof![Just(0.0), Just(-0.0), Just(1.0), Just(-1.0), Just(2.0), -3.0..3.0], 6),
    ) {
        let rho_max = 2.0;
        let cubes: Vec<Cube> = cubes
            .into_iter()
            .map(|(care, value)| {
                let care = if singles { 1 << (care % 6) } else { care };
                Cube::new(care, value & care)
            })
            .collect();
        let guard = Guard::from_cubes(cubes);
        let signed: Vec<f64> = rho.iter().flat_map(|&r| [r, -r]).collect();
        let dense = DenseGuard::new(&guard, |bit| PredId(bit as u32));
        let (value, witness) = dense.rho(&signed, rho_max);
        let (want, want_witness) = reference(&guard, &rho, rho_max);
        prop_assert_eq!(value.to_bits(), want.to_bits());
        prop_assert_eq!(witness, want_witness);
    }
}

/// The grid with its states not counted, so that its MDP computes every step in full: no
/// remembered predicate values, no remembered steps.
#[derive(Clone)]
struct Uncounted(Grid);

impl Env for Uncounted {
    type Action = usize;
    fn observation_names(&self) -> &[String] {
        self.0.observation_names()
    }
    fn observation(&self) -> &[f64] {
        self.0.observation()
    }
    fn action_space(&self) -> crate::runtime::env::ActionSpace {
        self.0.action_space()
    }
    fn reset(&mut self, rng: &mut StdRng) {
        self.0.reset(rng)
    }
    fn step(&mut self, action: &usize, rng: &mut StdRng) {
        self.0.step(action, rng)
    }
}

/// What a step shows of an MDP, floats by their bits.
fn seen<E: Env>(m: &mut Mdp<E>, t: Transition) -> String {
    let mut guidance = Vec::new();
    m.guidance(&mut guidance);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    format!(
        "{:?} {:?} {:?} {:?} {:?} {:?}",
        bits(&[t.reward, t.sparse, t.dense, m.potential]),
        (t.end, t.success, t.root_edge, t.witness),
        (m.automaton_states(), m.previous_automaton_states()),
        (m.root_failed(), m.root_accepts()),
        bits(&guidance),
        m.env().observation(),
    )
}

/// The steps a grid MDP remembers (the rows of a finite environment's states, and the
/// steps that leave every automaton where it was) pay exactly what the same steps computed
/// in full pay, flat and hierarchical, under every reward, through resets, set automaton
/// states and episodes stepped past their end; and both move the automata as the
/// [`Monitor`] does.
#[test]
fn remembered_steps_are_the_computed_ones() {
    use rand::{Rng, SeedableRng};
    let header = "var x, y; const th = 1.5;
        pred A = abs(x - 1) + abs(y - 1) < th; pred B = abs(x - 7) + abs(y - 7) < th;
        pred C = abs(x - 1) + abs(y - 7) < th; pred D = abs(x - 7) + abs(y - 1) < th;
        task phi1 = F A | F B; task phi2 = F (C & F D);";
    let tasks = [
        ("task main = F phi1 & F phi2;", false),
        ("task main = F phi1 & F phi2;", true),
        ("task mid = F phi1 & F phi2; task main = F mid;", false),
        ("task main = !B U (A & F C);", false),
        ("task safe = !B U A; task main = F safe & F phi2;", false),
        ("task main = (F A & F (C & F D)) | F (C & X D);", true),
    ];
    let rewards = [
        Reward::Paper,
        Reward::Potential { gamma: 0.99 },
        Reward::Acceptance { gamma: 0.9 },
        Reward::Progress { gamma: 0.95 },
    ];
    let (mut remembered, mut moved) = (0, 0);
    for (tasks, flat) in tasks {
        let text = format!("{header}\n{tasks}");
        let spec = crate::load_spec(&Source::new("grid.tl", text.as_str()), &[]).unwrap();
        let root = spec.root().unwrap();
        let art = Artifact::compile(&spec, &[], root, flat, DEFAULT_MAX_STATES).unwrap();
        let automata = art.automata();
        // each automaton moved one at a time by its own step, on the predicates at `obs`
        let monitor_step = |monitor: &mut Monitor, obs: &[f64]| {
            let x_or_y = |v: VarId| usize::from(art.vars[v.index()] == "y");
            monitor.step(|p| art.preds[p.index()].eval(&|v| obs[x_or_y(v)]).0);
        };
        for reward in rewards {
            for end_on_trap in [true, false] {
                let settings = Settings { reward, end_on_trap, horizon: 60, ..Settings::default() };
                let grid = Grid::new(9, |x, y| (x + y) as i64 % 3 != 0);
                let root = art.root.index();
                let mut counted = Mdp::new(grid.clone(), &art, root, settings).unwrap();
                let mut computed = Mdp::new(Uncounted(grid), &art, root, settings).unwrap();
                let sizes = counted.automaton_sizes();
                let (mut r1, mut r2) = (StdRng::seed_from_u64(7), StdRng::seed_from_u64(7));
                let mut choice = StdRng::seed_from_u64(11);
                let mut monitor = Monitor::new(&automata, root);
                let restart = |monitor: &mut Monitor, m: &Mdp<Grid>| {
                    monitor.reset();
                    monitor_step(monitor, m.env().observation());
                };
                counted.reset(&mut r1);
                computed.reset(&mut r2);
                restart(&mut monitor, &counted);
                for i in 0..2000 {
                    let action = choice.gen_range(0..ACTIONS);
                    let grid = counted.env();
                    let (x, y) = grid.next_cell(grid.cell(), action);
                    let row = counted.values.row_of[(y * 9 + x) as usize] as usize;
                    let at = row.wrapping_mul(counted.stays.tuples) + counted.key as usize;
                    let known = counted.stays.steps.get(at).is_some_and(Option::is_some);
                    let (a, b) = (counted.step(&action, &mut r1), computed.step(&action, &mut r2));
                    let ended = a.end.terminated || a.end.truncated;
                    remembered += usize::from(known);
                    moved += usize::from(counted.states != counted.previous);
                    monitor_step(&mut monitor, counted.env().observation());
                    assert_eq!(counted.automaton_states(), monitor.states(), "{tasks}, {i}");
                    let (a, b) = (seen(&mut counted, a), seen(&mut computed, b));
                    assert_eq!(a, b, "{tasks}, flat {flat}, {settings:?}, step {i}");
                    match choice.gen_range(0..100) {
                        0..2 => {
                            let states: Vec<u32> =
                                sizes.iter().map(|&n| choice.gen_range(0..n as u32)).collect();
                            counted.set_automaton_states(&states);
                            computed.set_automaton_states(&states);
                            monitor.set_states(&states);
                        }
                        2..4 => {
                            let (x, y) = (choice.gen_range(0..9), choice.gen_range(0..9));
                            counted.reset_with(|g| g.set_cell(x, y));
                            computed.reset_with(|g| g.0.set_cell(x, y));
                            restart(&mut monitor, &counted);
                        }
                        4..60 if ended => {
                            counted.reset(&mut r1);
                            computed.reset(&mut r2);
                            restart(&mut monitor, &counted);
                        }
                        _ => {}
                    }
                }
            }
        }
    }
    // most steps stay, and are remembered once met
    assert!(remembered > 50_000 && moved > 1000, "{remembered} remembered, {moved} moved");
}
