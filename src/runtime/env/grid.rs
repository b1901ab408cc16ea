//! The grid world of the paper, section 6.1.1 (SPEC 8.1): 9×9 cells, x, y in 0..8; actions 0
//! stay, 1 left (x−1), 2 right (x+1), 3 up (y+1), 4 down (y−1); a move off the grid stays.
//! Deterministic. An episode starts in a uniformly random cell where no predicate holds.

use rand::rngs::StdRng;
use rand::Rng;

use super::{ActionSpace, Env, FiniteEnv};

/// The number of actions.
pub const ACTIONS: usize = 5;

/// The grid world.
#[derive(Clone, Debug)]
pub struct Grid {
    size: i64,
    names: Vec<String>,
    cell: (i64, i64),
    /// The cell as the observation.
    obs: [f64; 2],
    starts: Vec<(i64, i64)>,
}

impl Grid {
    /// A `size`×`size` grid whose episodes start in a cell for which `is_start(x, y)` holds.
    ///
    /// # Panics
    /// If no cell may be a start.
    pub fn new(size: i64, is_start: impl Fn(f64, f64) -> bool) -> Grid {
        let starts: Vec<(i64, i64)> = (0..size)
            .flat_map(|y| (0..size).map(move |x| (x, y)))
            .filter(|&(x, y)| is_start(x as f64, y as f64))
            .collect();
        assert!(!starts.is_empty(), "some cell must be a start");
        Grid { size, names: vec!["x".into(), "y".into()], cell: (0, 0), obs: [0.0, 0.0], starts }
    }

    /// The side of the grid.
    pub fn size(&self) -> i64 {
        self.size
    }

    /// The cells an episode may start in.
    pub fn starts(&self) -> &[(i64, i64)] {
        &self.starts
    }

    /// The current cell.
    #[inline]
    pub fn cell(&self) -> (i64, i64) {
        self.cell
    }

    /// Puts the agent in a cell.
    #[inline]
    pub fn set_cell(&mut self, x: i64, y: i64) {
        self.cell = (x, y);
        self.obs = [x as f64, y as f64];
    }

    /// Where `action` leads from `(x, y)`.
    #[inline]
    pub fn next_cell(&self, (x, y): (i64, i64), action: usize) -> (i64, i64) {
        // a table, not a match: actions are random, and a mispredicted branch costs more
        // than the rest of the step
        const MOVES: [(i64, i64); ACTIONS] = [(0, 0), (-1, 0), (1, 0), (0, 1), (0, -1)];
        let (dx, dy) = MOVES.get(action).copied().unwrap_or((0, 0));
        let (nx, ny) = (x + dx, y + dy);
        if (0..self.size).contains(&nx) && (0..self.size).contains(&ny) {
            (nx, ny)
        } else {
            (x, y)
        }
    }
}

impl Env for Grid {
    type Action = usize;

    fn observation_names(&self) -> &[String] {
        &self.names
    }

    #[inline]
    fn observation(&self) -> &[f64] {
        &self.obs
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(ACTIONS)
    }

    fn reset(&mut self, rng: &mut StdRng) {
        let (x, y) = self.starts[rng.gen_range(0..self.starts.len())];
        self.set_cell(x, y);
    }

    #[inline]
    fn step(&mut self, action: &usize, _rng: &mut StdRng) {
        let (x, y) = self.next_cell(self.cell(), *action);
        self.set_cell(x, y);
    }

    fn state_count(&self) -> Option<usize> {
        Some((self.size * self.size) as usize)
    }

    #[inline]
    fn state_index(&self) -> usize {
        let (x, y) = self.cell();
        (y * self.size + x) as usize
    }
}

impl FiniteEnv for Grid {
    #[inline]
    fn set_state_index(&mut self, index: usize) {
        let size = self.size as usize;
        self.set_cell((index % size) as i64, (index / size) as i64);
    }

    fn is_deterministic(&self) -> bool {
        true
    }
}
