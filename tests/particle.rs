//! The particle world (SPEC 8.2): dynamics by hand, walls, layouts, and a scripted controller
//! that solves the task through the augmented MDP of `fixtures/specs/particle.tl`.

use rand::rngs::StdRng;
use rand::SeedableRng;
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::particle::{self, Particle};
use tlc::runtime::env::Env;
use tlc::runtime::mdp::{Mdp, Settings};
use tlc::span::Source;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[test]
fn dynamics_by_hand() {
    let mut w = Particle::new(0.1).unwrap();
    let mut rng = StdRng::seed_from_u64(0);
    w.set_state([0.0, 0.0], [0.0, 0.0]);
    // a = (1, −0.5): force (5, −2.5); v = (0.5, −0.25); p = (0.05, −0.025)
    w.step(&[1.0, -0.5], &mut rng);
    assert!(close(w.velocity()[0], 0.5) && close(w.velocity()[1], -0.25));
    assert!(close(w.position()[0], 0.05) && close(w.position()[1], -0.025));
    // a = (3, 0) clips to (1, 0): v = (0.75·0.5 + 0.5, 0.75·−0.25) = (0.875, −0.1875)
    w.step(&[3.0, 0.0], &mut rng);
    assert!(close(w.velocity()[0], 0.875) && close(w.velocity()[1], -0.1875));
    assert!(close(w.position()[0], 0.1375) && close(w.position()[1], -0.04375));
    let obs = w.observation();
    assert_eq!(obs.len(), 18);
    assert!(close(obs[0], 0.1375) && close(obs[3], -0.1875));
    let names = w.observation_names().join(",");
    assert_eq!(
        names,
        "px,py,vx,vy,r11x,r11y,r12x,r12y,r13x,r13y,r21x,r21y,r22x,r22y,r31x,r31y,r32x,r32y"
    );
}

#[test]
fn a_wall_clips_the_position_and_zeroes_that_velocity_component() {
    let mut w = Particle::new(0.1).unwrap();
    let mut rng = StdRng::seed_from_u64(0);
    w.set_state([0.98, 0.0], [0.5, 0.3]);
    // v = (0.375 + 0.5, 0.225 + 0.5) = (0.875, 0.725); px 1.0675 > 1: clipped, vx = 0
    w.step(&[1.0, 1.0], &mut rng);
    assert_eq!(w.position()[0], 1.0);
    assert_eq!(w.velocity()[0], 0.0);
    assert!(close(w.velocity()[1], 0.725) && close(w.position()[1], 0.0725));
    w.set_state([-0.99, -0.99], [-1.0, -1.0]);
    w.step(&[-1.0, 0.0], &mut rng);
    assert_eq!(w.position(), [-1.0, -1.0]);
    assert_eq!(w.velocity(), [0.0, 0.0]);
    // a NaN action is no push
    w.step(&[f64::NAN, 0.0], &mut rng);
    assert_eq!(w.velocity(), [0.0, 0.0]);
}

#[test]
fn thresholds_out_of_range_are_errors() {
    for th in [0.0, -0.1, 0.6, f64::NAN] {
        assert!(Particle::new(th).is_err(), "{th}");
    }
}

#[test]
fn sampled_layouts_satisfy_every_constraint() {
    let th = 0.1;
    let mut w = Particle::new(th).unwrap();
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..2000 {
        w.reset(&mut rng);
        let r = *w.regions();
        for (i, a) in r.iter().enumerate() {
            assert!(a.iter().all(|c| c.abs() <= particle::REGION_SPAN));
            for b in &r[i + 1..] {
                assert!(dist(*a, *b) >= particle::REGION_SEPARATION);
            }
        }
        let subs = *w.sub_regions();
        for (k, s) in subs.iter().enumerate() {
            let region = Particle::region_of(k);
            assert!(dist(*s, r[region]) <= particle::SUB_SPREAD + 1e-12);
            for (l, t) in subs.iter().enumerate().skip(k + 1) {
                if Particle::region_of(l) == region {
                    assert!(dist(*s, *t) >= particle::SUB_SEPARATION);
                }
            }
            assert!(dist(w.position(), *s) >= th);
        }
        assert!(w.position().iter().all(|c| c.abs() <= 1.0));
        assert_eq!(w.velocity(), [0.0, 0.0]);
    }
}

#[test]
fn the_same_seed_gives_the_same_layout() {
    let mut a = Particle::new(0.1).unwrap();
    let mut b = Particle::new(0.1).unwrap();
    let (mut ra, mut rb) = (StdRng::seed_from_u64(5), StdRng::seed_from_u64(5));
    for _ in 0..20 {
        a.reset(&mut ra);
        b.reset(&mut rb);
        assert_eq!(a.observation(), b.observation());
    }
    let mut c = Particle::new(0.1).unwrap();
    c.reset(&mut StdRng::seed_from_u64(6));
    assert_ne!(a.observation(), c.observation());
}

fn artifact(path: &str) -> Artifact {
    let text = std::fs::read_to_string(path).unwrap();
    let spec = tlc::load_spec(&Source::new(path, text.as_str()), &[]).unwrap();
    Artifact::compile(&spec, &[], spec.root().unwrap(), false, DEFAULT_MAX_STATES).unwrap()
}

/// What the task still needs, tracked from positions alone (not from the automata): R1 is
/// r11, or r12 and r13; R2 is r21 then r22; R3 is r31 and r32.
#[derive(Default)]
struct Needs {
    seen: [bool; 7],
    r22_after_r21: bool,
}

impl Needs {
    fn visit(&mut self, k: usize) {
        if k == 4 && self.seen[3] {
            self.r22_after_r21 = true;
        }
        self.seen[k] = true;
    }

    fn targets(&self) -> Vec<usize> {
        let s = &self.seen;
        let mut t = Vec::new();
        if !(s[0] || (s[1] && s[2])) {
            t.extend([0, 1, 2].into_iter().filter(|&k| !s[k]));
        }
        if !self.r22_after_r21 {
            t.push(if s[3] { 4 } else { 3 });
        }
        t.extend([5, 6].into_iter().filter(|&k| !s[k]));
        t
    }
}

/// Steers, with braking, to the nearest sub-region the task still needs; returns the episode's
/// length and whether the MDP reported success.
fn scripted_episode(mdp: &mut Mdp<Particle>, rng: &mut StdRng) -> (usize, bool) {
    mdp.reset(rng);
    let th = mdp.env().th();
    let mut needs = Needs::default();
    for steps in 1..=150 {
        let w = mdp.env();
        let p = w.position();
        let targets = needs.targets();
        let &k = targets
            .iter()
            .min_by(|&&a, &&b| dist(p, w.sub_regions()[a]).total_cmp(&dist(p, w.sub_regions()[b])))
            .expect("the MDP ends the episode when nothing is left");
        let goal = w.sub_regions()[k];
        let v = w.velocity();
        let a = [4.0 * (goal[0] - p[0]) - 1.0 * v[0], 4.0 * (goal[1] - p[1]) - 1.0 * v[1]];
        let t = mdp.step(&a, rng);
        let w = mdp.env();
        for (k, &s) in w.sub_regions().iter().enumerate() {
            if dist(w.position(), s) < th {
                needs.visit(k);
            }
        }
        assert_eq!(t.success, needs.targets().is_empty(), "the automata and the bookkeeping agree");
        if t.end.terminated || t.end.truncated {
            return (steps, t.success);
        }
    }
    unreachable!("the horizon truncates at 150")
}

#[test]
fn a_scripted_controller_solves_the_task_hierarchical_and_flat() {
    for path in ["fixtures/specs/particle.tl", "fixtures/specs/particle_flat.tl"] {
        let art = artifact(path);
        let settings = Settings { horizon: 150, ..Settings::default() };
        let mut mdp =
            Mdp::new(Particle::new(0.1).unwrap(), &art, art.root.index(), settings).unwrap();
        let mut rng = StdRng::seed_from_u64(2026);
        let mut lengths = Vec::new();
        for _ in 0..50 {
            let (len, success) = scripted_episode(&mut mdp, &mut rng);
            assert!(success, "{path}: failed after {len} steps");
            lengths.push(len);
        }
        lengths.sort_unstable();
        // measured: median 34, longest 43 (SPEC 8.2: a similar controller, median 31)
        assert!(lengths[25] <= 40, "{path}: median {} steps", lengths[25]);
    }
}

#[test]
fn clones_share_dense_guards_and_step_as_fresh_mdps() {
    // The first clone meets every automaton-state tuple first and fills the shared guards; the
    // second reads them. Both must pay, step for step, what an MDP of its own pays.
    for path in ["fixtures/specs/particle.tl", "fixtures/specs/particle_flat.tl"] {
        let art = artifact(path);
        let settings = Settings { horizon: 150, ..Settings::default() };
        let new = || Mdp::new(Particle::new(0.1).unwrap(), &art, art.root.index(), settings);
        let proto = new().unwrap();
        let (mut first, mut second, mut fresh) = (proto.clone(), proto.clone(), new().unwrap());
        for seed in 0..5 {
            let mut r = [0, 1, 2].map(|_| StdRng::seed_from_u64(seed));
            scripted_episode(&mut first, &mut r[0]);
            let [_, r1, r2] = &mut r;
            second.reset(r1);
            fresh.reset(r2);
            let mut k = 0.0f64;
            loop {
                k += 1.0;
                let a = [(0.7 * k).sin(), (0.3 * k).cos()];
                let (t1, t2) = (second.step(&a, r1), fresh.step(&a, r2));
                assert_eq!(t1, t2, "{path}: seed {seed}, step {k}");
                assert_eq!(second.automaton_states(), fresh.automaton_states());
                if t1.end.terminated || t1.end.truncated {
                    break;
                }
            }
        }
    }
}
