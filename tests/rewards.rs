//! Rewards computed by hand on the grid (SPEC 7, 8.1): equation 7 (flat) and equation 11
//! (hierarchical), and the potential-based variant. Regions: A (1,1), B (7,7), C (1,7),
//! D (7,1), each the cells at Manhattan distance < 1.5 from the centre; the robustness of A at
//! (x, y) is 1.5 − |x − 1| − |y − 1|. w = 0.2.

use rand::rngs::StdRng;
use rand::SeedableRng;
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::grid::Grid;
use tlc::runtime::mdp::{Mdp, Reward, Settings};
use tlc::span::Source;

const HEADER: &str = "var x, y; const th = 1.5;
pred A = abs(x - 1) + abs(y - 1) < th;
pred B = abs(x - 7) + abs(y - 7) < th;
pred C = abs(x - 1) + abs(y - 7) < th;
pred D = abs(x - 7) + abs(y - 1) < th;
task phi1 = F A | F B;
task phi2 = F (C & F D);\n";

const STAY: usize = 0;
const RIGHT: usize = 2;
const UP: usize = 3;
const DOWN: usize = 4;

fn mdp(tasks: &str, reward: Reward) -> Mdp<Grid> {
    let text = format!("{HEADER}{tasks}");
    let spec = tlc::load_spec(&Source::new("grid.tl", text.as_str()), &[]).unwrap();
    let art =
        Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap();
    let grid = Grid::new(9, |_, _| true);
    Mdp::new(grid, &art, art.root.index(), Settings { reward, ..Settings::default() }).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn hierarchical_reward_of_equation_11() {
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    // automaton states, children first: [phi1, phi2, main]
    m.reset_with(|g| g.set_cell(1, 3));
    assert_eq!(m.automaton_states(), [0, 0, 0]);

    // A high-level transition: (1,3) -> (1,2) enters A; phi1 accepts and main leaves 0.
    // C = {phi1, phi2} (both named on main's edges from 0), q_C = (0, 0), D^{q_C} = A | B | C.
    // At (1,2): A 0.5, B 1.5 - 11 = -9.5, C 1.5 - 5 = -3.5: r = 1 + 0.2 * 0.5.
    let t = m.step(&DOWN, &mut rng);
    assert_eq!((t.sparse, t.root_edge), (1.0, (0, 1)));
    assert!(close(t.reward, 1.1), "{t:?}");
    assert!(!t.end.terminated);

    // From main's state 1 only phi2 is named (the edge to acceptance reads phi2):
    // C = {phi2}, q_C = (0), D = C. At (1,3): C = 1.5 - 4 = -2.5: r = 0.2 * -2.5.
    let t = m.step(&UP, &mut rng);
    assert!(close(t.reward, -0.5), "{t:?}");
}

#[test]
fn sub_automaton_transition_without_a_high_level_one() {
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 4));
    // (1,4) -> (1,5)? C at (1,5) is 1.5 - 2 = -0.5: not yet. -> (1,6): C holds (0.5).
    let t = m.step(&UP, &mut rng);
    assert!(close(t.reward, 0.2 * -0.5), "{t:?}");
    let t = m.step(&UP, &mut rng);
    // phi2 moves 0 -> 1 (C & !D), main stays 0: no sparse term; D^{q_C} = A | B | C at (1,6):
    // A -3.5, B -5.5, C 0.5.
    assert_eq!((t.sparse, t.root_edge), (0.0, (0, 0)));
    assert_eq!(m.automaton_states(), [0, 1, 0]);
    assert!(close(t.reward, 0.1), "{t:?}");
    // Back to (1,5): now q_C = (0, 1): phi1 leaves on A | B, phi2 on D; D^{q_C} = A | B | D.
    // At (1,5): A -2.5, B -6.5, D 1.5 - 10 = -8.5.
    let t = m.step(&DOWN, &mut rng);
    assert!(close(t.reward, 0.2 * -2.5), "{t:?}");
}

#[test]
fn a_child_that_already_accepts_stays() {
    // F (phi1 & phi2): main's only edge out of 0 names both children.
    let mut m = mdp("task main = F (phi1 & phi2);", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    m.step(&DOWN, &mut rng); // enters A: phi1 accepts, main needs phi2 too
    assert_eq!(m.automaton_states(), [1, 0, 0]);
    m.step(&UP, &mut rng); // (1,3)
                           // (1,3) -> (1,4): q_C = (accepting, 0); phi1 stays with guard true, only phi2 can leave:
                           // D^{q_C} = C. At (1,4): C = 1.5 - 3 = -1.5.
    let t = m.step(&UP, &mut rng);
    assert!(close(t.reward, 0.2 * -1.5), "{t:?}");
}

#[test]
fn acceptance_of_the_root() {
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    m.step(&DOWN, &mut rng); // A: phi1 done, main 0 -> 1
    for _ in 0..4 {
        m.step(&UP, &mut rng); // to (1,6): C, phi2 0 -> 1
    }
    assert_eq!(m.automaton_states(), [1, 1, 1]);
    // down to (1,1), then right to (5,1)
    for _ in 0..5 {
        m.step(&DOWN, &mut rng);
    }
    for _ in 0..4 {
        m.step(&RIGHT, &mut rng);
    }
    assert_eq!(m.env().cell(), (5, 1));
    // (5,1) -> (6,1) enters D: phi2 accepts, main 1 -> accepting: sparse 1. q_C = (1) for
    // phi2 (the only child named from main's state 1), D^{q_C} = D, 0.5 at (6,1).
    let t = m.step(&RIGHT, &mut rng);
    assert_eq!(t.sparse, 1.0);
    assert!(close(t.reward, 1.1), "{t:?}");
    assert!(t.success && t.end.terminated && !t.end.truncated);
}

#[test]
fn flat_reward_of_equation_7() {
    let mut m = mdp("task main = (F A | F B) & F (C & F D);", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    // D^{q0} = A | B | C (D alone does not move the automaton). At (1,2): max(0.5, -9.5, -3.5).
    let t = m.step(&DOWN, &mut rng);
    assert!(close(t.reward, 0.5), "{t:?}");
    assert_eq!(t.sparse, 0.0, "equation 7 has no sparse term");
    assert_eq!(t.witness.map(|(p, positive)| (p.index(), positive)), Some((0, true)), "A");
    // Now A is done: D^q = C. Staying at (1,2): C = 1.5 - 5.
    let t = m.step(&STAY, &mut rng);
    assert!(close(t.reward, -3.5), "{t:?}");
    assert_eq!(t.witness.map(|(p, positive)| (p.index(), positive)), Some((2, true)), "C");
}

#[test]
fn potential_based_reward() {
    let gamma = 0.99;
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Potential { gamma });
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    // Φ(s̃) = 0.2 ρ(s, D^{q_C}) with s̃'s own states: at (1,3) with all at 0, D = A | B | C:
    // A -0.5, C -2.5: Φ = -0.1. After (1,2) (main in 1, C = {phi2}, D = C): C -3.5, Φ' = -0.7.
    let t = m.step(&DOWN, &mut rng);
    assert!(close(t.reward, 1.0 + gamma * -0.7 - (-0.1)), "{t:?}");
    assert!(close(t.dense, gamma * -0.7 + 0.1));
}

#[test]
fn three_levels_reward_the_sub_hierarchy() {
    let mut m = mdp("task mid = F phi1 & F phi2; task main = F mid;", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    // [phi1, phi2, mid, main]. From main's state 0, C = {mid}; mid's sub-hierarchy (mid,
    // phi1, phi2) changes state on A | B (phi1 accepts) or C (phi2 moves), so D = A | B | C:
    // at (1,2), max(0.5, -9.5, -3.5). main does not move: no sparse term.
    assert_eq!(m.automaton_states(), [0, 0, 0, 0]);
    let t = m.step(&DOWN, &mut rng);
    assert_eq!(t.sparse, 0.0);
    assert!(close(t.reward, 0.2 * 0.5), "{t:?}");
    // phi1 accepts and mid moved: only phi2 can change now, on C. At (1,3): C = -2.5.
    let t = m.step(&UP, &mut rng);
    assert!(close(t.reward, 0.2 * -2.5), "{t:?}");
    for _ in 0..3 {
        m.step(&UP, &mut rng);
    }
    for _ in 0..5 {
        m.step(&RIGHT, &mut rng);
    }
    for _ in 0..4 {
        m.step(&DOWN, &mut rng);
    }
    // (6,2), phi2 past C: D = D. Entering D at (6,1) accepts phi2, then mid, then main.
    let t = m.step(&DOWN, &mut rng);
    assert!(t.success && t.end.terminated, "{t:?}");
    assert!(close(t.reward, 1.0 + 0.2 * 0.5), "{t:?}");
}

#[test]
fn acceptance_reward_pays_only_at_acceptance() {
    let gamma = 0.99;
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Acceptance { gamma });
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    // The same Φ as the potential-based reward, but main leaving 0 pays nothing.
    let t = m.step(&DOWN, &mut rng);
    assert_eq!((t.sparse, t.root_edge), (0.0, (0, 1)));
    assert!(close(t.reward, gamma * -0.7 + 0.1), "{t:?}");
    // phi1 done, phi2 past C, main in 1: entering D at (6,1) accepts; Φ' = 0, sparse term 1.
    m.reset_with(|g| g.set_cell(6, 2));
    m.set_automaton_states(&[1, 1, 1]);
    // Φ(s̃) at (6,2) with main in 1 (C = {phi2}, phi2 in 1, D = D): D = 1.5 - 2, Φ = -0.1.
    let t = m.step(&DOWN, &mut rng);
    assert!(t.success && t.end.terminated);
    assert!(close(t.reward, 1.0 + gamma * 0.0 - (-0.1)), "{t:?}");
    assert_eq!(t.sparse, 1.0);
}

#[test]
fn horizon_truncates_and_trap_terminates() {
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(4, 4));
    let mut last = None;
    for _ in 0..100 {
        last = Some(m.step(&STAY, &mut rng));
    }
    let end = last.unwrap().end;
    assert!(end.truncated && !end.terminated);
    // X A from (4,4): A fails at step 1, the root enters its trap
    let mut m = mdp("task main = X A;", Reward::Paper);
    m.reset_with(|g| g.set_cell(4, 4));
    let t = m.step(&STAY, &mut rng);
    assert!(t.end.terminated && !t.success);
}

#[test]
fn progress_potential_counts_the_transitions_each_automaton_still_needs() {
    let gamma = 0.9;
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Progress { gamma });
    let mut rng = StdRng::seed_from_u64(0);
    m.reset_with(|g| g.set_cell(1, 3));
    // distances to acceptance, one atom per step: phi1 = F A | F B: 1; phi2 = F (C & F D): 2;
    // main = F phi1 & F phi2: 2. At (1,3): Φ = 0.2·(-0.5) - 5 = -5.1.
    // After (1,2): phi1 accepts (0), phi2 2, main in 1 (1): Φ' = 0.2·(-3.5) - 3 = -3.7.
    let t = m.step(&DOWN, &mut rng);
    assert!(close(t.reward, 1.0 + gamma * -3.7 - (-5.1)), "{t:?}");
    // back to (1,3): no automaton moves; Φ'' = 0.2·(-2.5) - 3 = -3.5
    let t = m.step(&UP, &mut rng);
    assert!(close(t.reward, gamma * -3.5 - (-3.7)), "{t:?}");
}

#[test]
fn guidance_is_the_dense_term_and_its_gradient() {
    let mut m = mdp("task main = F phi1 & F phi2;", Reward::Paper);
    let mut rng = StdRng::seed_from_u64(0);
    // At (1,3), all states 0: D = A | B | C, attained by A (1.5 - 0 - 2 = -0.5); ∂/∂x of
    // 1.5 - |x - 1| - |y - 1| is 0 at x = 1 (the kink, by central differences), ∂/∂y is -1.
    m.reset_with(|g| g.set_cell(1, 3));
    let mut g = Vec::new();
    m.guidance(&mut g);
    assert_eq!(g.len(), 3);
    assert!(close(g[0], -0.5) && g[1].abs() < 1e-9 && (g[2] + 1.0).abs() < 1e-6, "{g:?}");
    // After A (main in 1, D = C at (1,7)): from (3,2), ρ = 1.5 - 2 - 5, ∂x = -1, ∂y = +1.
    m.step(&DOWN, &mut rng);
    m.reset_with(|g| g.set_cell(3, 2));
    m.set_automaton_states(&[1, 0, 1]);
    g.clear();
    m.guidance(&mut g);
    assert!(close(g[0], -5.5) && (g[1] + 1.0).abs() < 1e-6 && (g[2] - 1.0).abs() < 1e-6, "{g:?}");
    // Once the root accepts there is nothing left to guide
    m.set_automaton_states(&[1, 1, 3]);
    g.clear();
    m.guidance(&mut g);
    assert_eq!(g, [0.0; 3]);
}
