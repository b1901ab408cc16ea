//! The augmented step allocates nothing once the automaton-state tuples it meets have been
//! seen (their dense guards are built on first sight and kept): the same episodes, run twice,
//! allocate on the first pass only. A counting global allocator sees every allocation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::env::grid::{Grid, ACTIONS};
use tlc::runtime::mdp::{Mdp, Reward, Settings};
use tlc::span::Source;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn run(mdp: &mut Mdp<Grid>, actions: &[usize], seed: u64) -> f64 {
    let mut rng = StdRng::seed_from_u64(seed);
    mdp.reset(&mut rng);
    let mut total = 0.0;
    for a in actions {
        let t = mdp.step(a, &mut rng);
        total += t.reward;
        if t.end.terminated || t.end.truncated {
            mdp.reset(&mut rng);
        }
    }
    total
}

#[test]
fn steps_allocate_nothing_once_their_tuples_are_known() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/fixtures/specs/grid.tl"))
            .unwrap();
    let spec = tlc::load_spec(&Source::new("grid.tl", text.as_str()), &[]).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    let actions: Vec<usize> = (0..20_000).map(|_| rng.gen_range(0..ACTIONS)).collect();
    for flat in [false, true] {
        let art =
            Artifact::compile(&spec, &[], spec.root().unwrap(), flat, DEFAULT_MAX_STATES).unwrap();
        for reward in [Reward::Paper, Reward::Potential { gamma: 0.99 }] {
            let grid = Grid::new(9, |x, y| (x + y) as i64 % 4 == 1);
            let settings = Settings { reward, ..Settings::default() };
            let mut mdp = Mdp::new(grid, &art, art.root.index(), settings).unwrap();
            let first = ALLOCATIONS.load(Ordering::Relaxed);
            let a = run(&mut mdp, &actions, 1);
            let second = ALLOCATIONS.load(Ordering::Relaxed);
            let b = run(&mut mdp, &actions, 1);
            let after = ALLOCATIONS.load(Ordering::Relaxed);
            assert_eq!(a, b, "the same episodes");
            assert!(second > first, "the first pass fills the caches (flat {flat})");
            assert_eq!(after - second, 0, "flat {flat}, {reward:?}");
        }
    }
}
