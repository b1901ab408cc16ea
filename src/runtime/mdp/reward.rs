//! What an augmented MDP pays and how it is set: the rewards of SPEC 7 ([`Reward`]), the
//! settings ([`Settings`]) and the `[mdp]` table of run configs that gives them
//! ([`MdpConfig`]), and what a step returns ([`Transition`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, ErrorKind, Result};
use crate::logic::PredId;
use crate::runtime::env::StepEnd;

/// Which reward the MDP pays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reward {
    /// The paper's: equation 7 (flat) or 11 (hierarchical).
    Paper,
    /// Potential-based shaping with discount `gamma`.
    Potential {
        /// The learner's discount.
        gamma: f64,
    },
    /// The same shaping over a sparse reward paid once, when the root accepts: its optimal
    /// policies are those of "accept as soon as possible", so they take shortest paths (the
    /// progress-paying variants can prefer detours that collect more progress).
    Acceptance {
        /// The learner's discount.
        gamma: f64,
    },
    /// Potential-based shaping whose potential also counts automaton progress (beyond the
    /// paper and SPEC 7's variant): Φ(s̃) = −Σ_i d_i(q_i) + w·ρ(s, D), d_i(q) the fewest
    /// steps automaton i needs from q to accept when at most one atom holds per step (0 once
    /// the root accepts). Entering
    /// a sub-region that advances a sub-task is paid at once, where `Potential`'s Φ drops
    /// because the dense target moves farther away.
    Progress {
        /// The learner's discount.
        gamma: f64,
    },
}

/// Settings of an augmented MDP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The weight w of the dense term (hierarchical and potential-based rewards).
    pub w: f64,
    /// ρ_max: predicate robustness is saturated to [−ρ_max, ρ_max].
    pub rho_max: f64,
    /// Whether entering the root's trap ends the episode.
    pub end_on_trap: bool,
    /// The episode length at which it is truncated.
    pub horizon: usize,
    /// The reward.
    pub reward: Reward,
    /// The learner's discount γ: with the horizon, it bounds what the rest of an episode can
    /// lose, and so the paper reward's penalty for the trap ([`super::Mdp::trap_reward`]).
    pub discount: f64,
}

impl Settings {
    /// The most steps whose rewards the trap's penalty must outweigh: the horizon, or the
    /// effective horizon 1/(1 − γ) of a discounted learner when that is shorter (a discounted
    /// return loses at most R/(1 − γ) over any continuation, however long the episode).
    pub fn effective_horizon(&self) -> f64 {
        let discounted =
            if self.discount < 1.0 { 1.0 / (1.0 - self.discount) } else { f64::INFINITY };
        discounted.min(self.horizon as f64)
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            w: 0.2,
            rho_max: 100.0,
            end_on_trap: true,
            horizon: 100,
            reward: Reward::Paper,
            discount: 0.99,
        }
    }
}

/// The reward, as a config names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardName {
    /// Equation 7 (flat) or 11 (hierarchical).
    Paper,
    /// Potential-based shaping (SPEC 7), with the learner's discount.
    Potential,
    /// Potential-based shaping over a reward paid only at acceptance.
    Acceptance,
    /// Potential-based shaping that also counts automaton progress ([`Reward::Progress`]).
    Progress,
}

impl RewardName {
    /// The reward it names, the shaped ones with the learner's discount `gamma`.
    pub fn with_discount(self, gamma: f64) -> Reward {
        match self {
            RewardName::Paper => Reward::Paper,
            RewardName::Potential => Reward::Potential { gamma },
            RewardName::Acceptance => Reward::Acceptance { gamma },
            RewardName::Progress => Reward::Progress { gamma },
        }
    }
}

/// The longest episode a config may ask for (`mdp.horizon`).
pub const MAX_HORIZON: usize = 100_000;

/// The augmented MDP's settings as the `[mdp]` table of every run config gives them, whatever
/// the learner and the world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MdpConfig {
    /// Weight w of the dense term (Table 1: 0.2).
    pub w: f64,
    /// ρ_max, the saturation of predicate robustness.
    pub rho_max: f64,
    /// Whether the root's trap ends an episode.
    pub end_on_trap: bool,
    /// Episode horizon; unset, the world's (grid 100, particle 150). A run saves the value it
    /// used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// The reward: `paper` (equation 7 or 11), `potential` (SPEC 7, with the learner's
    /// discount), `acceptance` or `progress` (see [`Reward`]).
    pub reward: RewardName,
}

impl Default for MdpConfig {
    fn default() -> Self {
        let s = Settings::default();
        MdpConfig {
            w: s.w,
            rho_max: s.rho_max,
            end_on_trap: s.end_on_trap,
            horizon: None,
            reward: RewardName::Paper,
        }
    }
}

impl MdpConfig {
    /// Checks every value's range (errors name the field, `mdp.w: ...`).
    pub fn check(&self) -> Result<()> {
        let bad = |f: &str, why: &str| Err(Error::new(ErrorKind::Usage, format!("mdp.{f}: {why}")));
        if !(self.w >= 0.0 && self.w.is_finite()) {
            return bad("w", "must be a non-negative number");
        }
        if !(self.rho_max > 0.0 && self.rho_max.is_finite()) {
            return bad("rho_max", "must be positive");
        }
        match self.horizon {
            Some(0) => bad("horizon", "must be positive"),
            Some(h) if h > MAX_HORIZON => bad(
                "horizon",
                &format!("must be at most {MAX_HORIZON}, the longest episode tlc runs"),
            ),
            _ => Ok(()),
        }
    }

    /// The MDP's settings, the shaped rewards with the learner's discount `gamma`, and the
    /// horizon `default_horizon` when the config sets none.
    pub fn settings(&self, gamma: f64, default_horizon: usize) -> Settings {
        Settings {
            w: self.w,
            rho_max: self.rho_max,
            end_on_trap: self.end_on_trap,
            horizon: self.horizon.unwrap_or(default_horizon),
            reward: self.reward.with_discount(gamma),
            discount: gamma,
        }
    }
}

/// What one step gave.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transition {
    /// The reward paid.
    pub reward: f64,
    /// The sparse term: 1 when the root left its state for another non-trap state (0 for the
    /// paper's flat reward, which has none).
    pub sparse: f64,
    /// The dense term as paid: ρ(s', D^q) (flat), w·ρ(s', D^{q_C}) (hierarchical), or
    /// γΦ(s̃') − Φ(s̃) (potential-based).
    pub dense: f64,
    /// How the step ended.
    pub end: StepEnd,
    /// Whether the root accepts now.
    pub success: bool,
    /// The root's state before and after the step.
    pub root_edge: (u32, u32),
    /// The literal whose robustness the dense term's ρ is (ρ of the next state's Φ for the
    /// shaped rewards); `None` when a constant guard gave it.
    pub witness: Option<Literal>,
}

/// A predicate literal: the predicate, and whether it is positive.
pub type Literal = (PredId, bool);
