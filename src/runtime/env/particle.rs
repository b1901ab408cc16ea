//! The particle world of the paper's section 6.1.2 (SPEC 8.2): a point mass in [−1, 1]² with
//! the multi-agent particle environment's dynamics, three regions each holding two or three
//! sub-regions, all redrawn every episode.
//!
//! Dynamics, with dt = 0.1 and m = 1: force = 5·clip(a, −1, 1), v ← 0.75·v + force·dt/m,
//! p ← p + v·dt; a coordinate that leaves the arena is clipped back to the wall and that
//! velocity component zeroed.
//!
//! Layout: region centres uniform in [−0.65, 0.65]², pairwise at least 0.75 apart; R1 holds
//! r11, r12, r13, R2 holds r21, r22, R3 holds r31, r32, their centres uniform (by area) in the
//! disc of radius 0.25 around their region's centre, at least 0.2 apart within a region. The
//! agent starts at rest, uniform in the arena, at distance ≥ th from every sub-region centre.
//! Every constraint is met by rejection sampling of the whole set it constrains, so each set is
//! uniform over the configurations that satisfy it.

use rand::rngs::StdRng;
use rand::Rng;

use super::{ActionSpace, Env};
use crate::error::{Error, ErrorKind, Result};

/// The integration step.
pub const DT: f64 = 0.1;
/// The mass.
pub const MASS: f64 = 1.0;
/// The force per unit of (clipped) action.
pub const FORCE: f64 = 5.0;
/// The velocity damping per step.
pub const DAMPING: f64 = 0.25;
/// Region centres are drawn in [−REGION_SPAN, REGION_SPAN]².
pub const REGION_SPAN: f64 = 0.65;
/// The minimum distance between region centres.
pub const REGION_SEPARATION: f64 = 0.75;
/// The radius of a region (sub-region centres lie within `SUB_SPREAD` of its centre).
pub const REGION_RADIUS: f64 = 0.35;
/// The radius of the disc around a region centre that holds its sub-region centres.
pub const SUB_SPREAD: f64 = 0.25;
/// The minimum distance between the sub-region centres of one region.
pub const SUB_SEPARATION: f64 = 0.2;
/// How many sub-regions each region holds.
pub const SUBS: [usize; 3] = [3, 2, 2];
/// The sub-regions' names, in observation order.
pub const SUB_NAMES: [&str; 7] = ["r11", "r12", "r13", "r21", "r22", "r31", "r32"];

/// The particle world.
#[derive(Clone, Debug)]
pub struct Particle {
    th: f64,
    names: Vec<String>,
    p: [f64; 2],
    v: [f64; 2],
    regions: [[f64; 2]; 3],
    subs: [[f64; 2]; 7],
    obs: Vec<f64>,
    relative: bool,
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

impl Particle {
    /// A world whose sub-regions have radius `th` (the spec's constant; the start keeps that
    /// distance from every sub-region centre). `th` must be in (0, 0.5]: seven discs of
    /// radius 0.5 cannot cover the arena, so a start always exists.
    pub fn new(th: f64) -> Result<Particle> {
        if !(th > 0.0 && th <= 0.5) {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("the particle world's threshold th = {th} must be in (0, 0.5]"),
            )
            .with_help("set it with `--set th=...` (the paper's fixture uses 0.1)"));
        }
        let mut names: Vec<String> = ["px", "py", "vx", "vy"].map(String::from).to_vec();
        for s in SUB_NAMES {
            names.push(format!("{s}x"));
            names.push(format!("{s}y"));
        }
        let mut world = Particle {
            th,
            names,
            p: [0.0; 2],
            v: [0.0; 2],
            regions: [[0.0; 2]; 3],
            subs: [[0.0; 2]; 7],
            obs: vec![0.0; 18],
            relative: false,
        };
        world.observe();
        Ok(world)
    }

    /// The same world handing learners the sub-region centres relative to the agent
    /// (r_ij − p) instead of absolute, when `relative` ([`Env::learner_view`]; a departure from
    /// the paper: the same information, but a network no longer has to learn the
    /// differences; see tools/ppo-repro/README.md).
    pub fn relative_positions(mut self, relative: bool) -> Particle {
        self.relative = relative;
        self
    }

    /// The sub-regions' radius.
    pub fn th(&self) -> f64 {
        self.th
    }

    /// The agent's position.
    pub fn position(&self) -> [f64; 2] {
        self.p
    }

    /// The agent's velocity.
    pub fn velocity(&self) -> [f64; 2] {
        self.v
    }

    /// The region centres R1, R2, R3.
    pub fn regions(&self) -> &[[f64; 2]; 3] {
        &self.regions
    }

    /// The sub-region centres, in the order of [`SUB_NAMES`].
    pub fn sub_regions(&self) -> &[[f64; 2]; 7] {
        &self.subs
    }

    /// Which region (0, 1, 2) sub-region `k` belongs to.
    pub fn region_of(k: usize) -> usize {
        match k {
            0..=2 => 0,
            3 | 4 => 1,
            _ => 2,
        }
    }

    /// Places the agent (tests, scripted starts).
    pub fn set_state(&mut self, p: [f64; 2], v: [f64; 2]) {
        self.p = p;
        self.v = v;
        self.observe();
    }

    /// Sets the layout (tests, plots).
    pub fn set_layout(&mut self, regions: [[f64; 2]; 3], subs: [[f64; 2]; 7]) {
        self.regions = regions;
        self.subs = subs;
        self.observe();
    }

    fn observe(&mut self) {
        self.obs[0] = self.p[0];
        self.obs[1] = self.p[1];
        self.obs[2] = self.v[0];
        self.obs[3] = self.v[1];
        for (k, s) in self.subs.iter().enumerate() {
            self.obs[4 + 2 * k] = s[0];
            self.obs[5 + 2 * k] = s[1];
        }
    }

    fn draw_layout(&mut self, rng: &mut StdRng) {
        loop {
            for r in &mut self.regions {
                *r = [
                    rng.gen_range(-REGION_SPAN..=REGION_SPAN),
                    rng.gen_range(-REGION_SPAN..=REGION_SPAN),
                ];
            }
            let [a, b, c] = self.regions;
            if dist(a, b) >= REGION_SEPARATION
                && dist(a, c) >= REGION_SEPARATION
                && dist(b, c) >= REGION_SEPARATION
            {
                break;
            }
        }
        let mut first = 0;
        for (region, &count) in SUBS.iter().enumerate() {
            let centre = self.regions[region];
            let subs = &mut self.subs[first..first + count];
            loop {
                for s in subs.iter_mut() {
                    // uniform by area: radius ∝ √u
                    let r = SUB_SPREAD * rng.gen::<f64>().sqrt();
                    let angle = rng.gen_range(0.0..std::f64::consts::TAU);
                    *s = [centre[0] + r * angle.cos(), centre[1] + r * angle.sin()];
                }
                let apart = (0..count)
                    .all(|i| (i + 1..count).all(|j| dist(subs[i], subs[j]) >= SUB_SEPARATION));
                if apart {
                    break;
                }
            }
            first += count;
        }
    }
}

impl Env for Particle {
    type Action = [f64; 2];

    fn observation_names(&self) -> &[String] {
        &self.names
    }

    fn observation(&self) -> &[f64] {
        &self.obs
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Box { low: vec![-1.0; 2], high: vec![1.0; 2] }
    }

    /// With [`Particle::relative_positions`], the sub-region centres relative to the agent
    /// (r_ij − p) instead of absolute.
    fn learner_view(&self, obs: &mut [f64]) {
        if self.relative {
            // px, py, vx, vy, then the sub-region centres' (x, y) pairs (SPEC 8.2)
            let (px, py) = (obs[0], obs[1]);
            for pair in obs[4..4 + 2 * SUB_NAMES.len()].chunks_exact_mut(2) {
                pair[0] -= px;
                pair[1] -= py;
            }
        }
    }

    fn reset(&mut self, rng: &mut StdRng) {
        'layout: loop {
            self.draw_layout(rng);
            // the free set always has positive area (th ≤ 0.5), but may be small: redraw the
            // layout after many misses rather than loop on one
            for _ in 0..10_000 {
                let p = [rng.gen_range(-1.0..=1.0), rng.gen_range(-1.0..=1.0)];
                if self.subs.iter().all(|&s| dist(p, s) >= self.th) {
                    self.p = p;
                    break 'layout;
                }
            }
        }
        self.v = [0.0; 2];
        self.observe();
    }

    fn step(&mut self, action: &[f64; 2], _rng: &mut StdRng) {
        for (i, &a) in action.iter().enumerate() {
            // a NaN action pushes nothing
            let a = if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) };
            self.v[i] = self.v[i] * (1.0 - DAMPING) + FORCE * a * DT / MASS;
            self.p[i] += self.v[i] * DT;
            if self.p[i].abs() > 1.0 {
                self.p[i] = self.p[i].clamp(-1.0, 1.0);
                self.v[i] = 0.0;
            }
        }
        self.observe();
    }
}
