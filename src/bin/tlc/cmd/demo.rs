//! `tlc demo`: the grid task of the paper, hierarchical and flat, from nothing but the binary.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use tlc::artifact::Artifact;
use tlc::automaton::DEFAULT_MAX_STATES;
use tlc::runtime::qlearn::mean_std;
use tlc::runtime::train::{read_curve, train_grid, GridConfig};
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
    let settings = [
        ("paper", GridConfig::default()),
        ("shortest", GridConfig::from_toml("configs/grid-shortest.toml (embedded)", SHORTEST)?),
    ];
    let dir = Path::new(&args.out);
    print_line(out, "| settings | variant | success (per seed) | episode length | optimality gap (per seed) | wall time (median) |")?;
    print_line(out, "|---|---|---|---|---|---|")?;
    for (setting, config) in &settings {
        let mut curves = Vec::new();
        for (variant, artifact) in &variants {
            let (mut success, mut lengths, mut gaps, mut times, mut runs) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for seed in 0..args.seeds {
                let config = GridConfig { seed, ..config.clone() };
                let run = dir.join(format!("{setting}-{variant}-seed{seed}"));
                let start = Instant::now();
                let s = train_grid(artifact, artifact.root.index(), &config, &run, None, |_| {})?;
                times.push(start.elapsed().as_secs_f64());
                success.push(format!("{:.2}", s.success_rate));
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
            print_line(
                out,
                &format!(
                    "| {setting} | {variant} | {} | {lm:.1} ± {ls:.1} | {} | {:.0} ms |",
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
    }
    print_line(
        out,
        &format!(
            "\nRuns (config.toml, metrics.csv, summary.json, trajectories.png, arrow_maps.png) and learning_curves_*.png are in {}",
            dir.display()
        ),
    )?;
    Ok(Outcome::Yes)
}
