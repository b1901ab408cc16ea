//! `tlc demo`: the grid task of the paper, hierarchical and flat, from nothing but the binary.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::learn::mean_std;
use tlc::runtime::run::grid::{train_grid, GridConfig};
use tlc::runtime::run::metrics::read_curve;
use tlc::span::Source;
use tlc::{Error, ErrorKind, Result};

use crate::args::DemoArgs;
use crate::{print_line, Outcome};

const GRID_SPEC: &str = include_str!("../../../../fixtures/specs/grid.tl");
const SHORTEST: &str = include_str!("../../../../configs/grid-shortest.toml");

pub fn run(args: &DemoArgs, out: &mut impl Write) -> Result<Outcome> {
    if args.seeds == 0 {
        return Err(Error::new(ErrorKind::Usage, "--seeds must be at least 1"));
    }
    let spec = tlc::load_spec(&Source::new("grid.tl (embedded)", GRID_SPEC), &[])?;
    let root = spec.root()?;
    let variants = [
        ("hierarchical", Artifact::compile(&spec, &[], root, false, DEFAULT_MAX_STATES)?),
        ("flat", Artifact::compile(&spec, &[], root, true, DEFAULT_MAX_STATES)?),
    ];
    // What works first, then the paper's values as the comparison (SPEC 9, 10).
    let settings = [
        (
            "shortest",
            GridConfig::from_toml("configs/grid-shortest.toml (embedded)", SHORTEST)?,
            "reward paid only at acceptance, Q started optimistic, so shortest paths are \
             optimal; rate 1 is exact on a deterministic grid",
        ),
        (
            "paper",
            GridConfig::paper(),
            "learning rate 0.03 leaves Q unconverged after 1.5e5 updates, and the paper's reward \
             can pay hovering more than finishing",
        ),
    ];
    let dir = Path::new(&args.out);
    refuse_existing(dir, args.force)?;
    let _lock = crate::input::lock_dir(dir)?;
    print_line(
        out,
        &format!(
            "The paper's grid task (section 6.1.1), hierarchical and flat, tabular Q-learning, \
             {} seed{} each.\nFirst the settings that reach the optimum \
             (the defaults of `tlc train`, configs/grid-shortest.toml), then the paper's settings for comparison.\n",
            args.seeds,
            if args.seeds == 1 { "" } else { "s" }
        ),
    )?;
    print_line(out, "| settings | variant | success (per seed) | episode length | optimality gap (per seed) | wall time (median) | why |")?;
    print_line(out, "|---|---|---|---|---|---|---|")?;
    let mut figures = Vec::new();
    for (setting, config, why) in &settings {
        let mut curves = Vec::new();
        for (variant, artifact) in &variants {
            let (mut success, mut lengths, mut gaps, mut times, mut runs) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            let mut optimal = true;
            for seed in 0..args.seeds {
                let config = GridConfig { seed, ..config.clone() };
                let run = dir.join(format!("{setting}-{variant}-seed{seed}"));
                let start = Instant::now();
                let s = train_grid(artifact, artifact.root.index(), &config, &run, None, |_| {})?;
                times.push(start.elapsed().as_secs_f64());
                success.push(format!("{:.2}", s.success_rate));
                optimal &= s.success_rate == 1.0 && s.optimality_gap_mean == 0.0;
                lengths.extend(s.evaluation.iter().map(|e| e.length as f64));
                gaps.push(if s.optimality_gap_mean.is_nan() {
                    "–".to_string()
                } else {
                    format!("{:.2}", s.optimality_gap_mean)
                });
                runs.push(read_curve(&run)?);
            }
            times.sort_by(f64::total_cmp);
            let (lm, ls) = mean_std(&lengths);
            // the reason holds for what was measured: say so when a run departs from it
            let why = match (*setting, optimal) {
                ("shortest", false) => {
                    format!("{why} (expected 100% at the optimum: not reached here)")
                }
                ("paper", true) => "the paper's values, optimal here too".to_string(),
                _ => why.to_string(),
            };
            print_line(
                out,
                &format!(
                    "| {setting} | {variant} | {} | {lm:.1} ± {ls:.1} | {} | {:.0} ms | {why} |",
                    success.join(" "),
                    gaps.join(" "),
                    times[times.len() / 2] * 1e3
                ),
            )?;
            let seeds =
                if args.seeds == 1 { "1 seed".into() } else { format!("{} seeds", args.seeds) };
            curves.push(tlc::plot::pool(&format!("{variant} ({seeds})"), &runs));
        }
        let figure = dir.join(format!("learning_curves_{setting}.png"));
        // the band is the pooled std over every episode of the seeds (`tlc::plot::pool`)
        let title = format!(
            "Grid, {setting} settings: episode length (mean over seeds ± std over their episodes)"
        );
        tlc::plot::learning_curves(&figure, &title, &curves)?;
        figures.push(figure);
    }
    print_line(out, "\nPlots:")?;
    let shortest =
        |variant: &str, file: &str| dir.join(format!("shortest-{variant}-seed0")).join(file);
    let plots = [
        (figures[0].clone(), "learning curves, settings that reach the optimum"),
        (figures[1].clone(), "learning curves, the paper's settings"),
        (
            shortest("hierarchical", "trajectories.png"),
            "greedy episodes over the regions (hierarchical)",
        ),
        (
            shortest("hierarchical", "arrow_maps.png"),
            "sub-policies per automaton state (the paper's Figure 3)",
        ),
        (shortest("flat", "trajectories.png"), "greedy episodes over the regions (flat)"),
    ];
    for (path, what) in plots {
        print_line(out, &format!("  {}  {what}", path.display()))?;
    }
    print_line(
        out,
        &format!(
            "Every run (config.toml, metrics.csv, summary.json, qtable.json and its PNGs) is in {}/SETTINGS-VARIANT-seedN/",
            dir.display()
        ),
    )?;
    Ok(Outcome::Yes)
}

/// A demo into a directory that already holds something would replace its runs and plots:
/// refused unless `--force` (as `tlc train` refuses an existing run).
fn refuse_existing(dir: &Path, force: bool) -> Result<()> {
    let mut entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        // missing (created later), or not a directory (refused later, by name)
        Err(_) => return Ok(()),
    };
    if force || entries.next().is_none() {
        return Ok(());
    }
    Err(Error::new(
        ErrorKind::Usage,
        format!(
            "`{}` already exists and is not empty: the demo would replace its runs and plots",
            dir.display()
        ),
    )
    .with_help("choose another --out, remove the directory, or pass --force to replace it"))
}
