//! Reading a run directory back: its learning curve from `metrics.csv`, and which learner and
//! task it holds.

use std::path::Path;

use crate::error::{Error, ErrorKind, Result};
use crate::plot;
use crate::runtime::learn::MetricsRow;

/// A learning curve from metrics rows.
pub fn curve(label: &str, rows: &[MetricsRow]) -> plot::Curve {
    plot::Curve {
        label: label.to_string(),
        points: rows
            .iter()
            .map(|r| plot::CurvePoint {
                env_steps: r.env_steps as f64,
                length_mean: r.episode_length_mean,
                length_std: r.episode_length_std,
                success: r.success_fraction,
            })
            .collect(),
    }
}

/// The learning curve of a run directory (its `metrics.csv`), labelled with the directory's
/// name and, from `summary.json` when there is one, the task and whether it is hierarchical.
pub fn read_curve(dir: &Path) -> Result<plot::Curve> {
    let path = dir.join("metrics.csv");
    let bad = |line: usize, why: String| {
        Error::new(ErrorKind::Usage, format!("{}:{line}: {why}", path.display()))
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::new(ErrorKind::Io, format!("cannot read `{}`: {e}", path.display()))
            .with_help("a run directory holds the metrics.csv that `tlc train` wrote")
    })?;
    let mut lines = text.trim_start_matches('\u{feff}').lines();
    let header: Vec<&str> =
        lines.next().unwrap_or("").split(',').map(|h| h.trim().trim_matches('"')).collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| bad(1, format!("no column `{name}`")))
    };
    let (steps, mean, std, success) = (
        column("env_steps")?,
        column("episode_length_mean")?,
        column("episode_length_std")?,
        column("success_fraction")?,
    );
    let mut points = Vec::new();
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |c: usize| {
            cells.get(c).and_then(|v| v.trim().parse::<f64>().ok()).ok_or_else(|| {
                bad(i + 2, format!("`{}` is not a number", cells.get(c).unwrap_or(&"")))
            })
        };
        points.push(plot::CurvePoint {
            env_steps: num(steps)?,
            length_mean: num(mean)?,
            length_std: num(std)?,
            success: num(success)?,
        });
    }
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let label = match run_kind(dir) {
        Some(kind) => format!("{name}: {kind}"),
        None => name,
    };
    Ok(plot::Curve { label, points })
}

/// Which learner wrote a run directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunKind {
    /// A Q-learning run (`qtable.json`).
    QLearning,
    /// A PPO run (`checkpoint.json`).
    Ppo,
}

impl RunKind {
    /// The learner of the run in `dir`: PPO runs hold `checkpoint.json`, Q-learning runs
    /// `qtable.json`; `None` for neither.
    pub fn of(dir: &Path) -> Option<RunKind> {
        if dir.join("checkpoint.json").exists() {
            Some(RunKind::Ppo)
        } else if dir.join("qtable.json").exists() {
            Some(RunKind::QLearning)
        } else {
            None
        }
    }
}

/// What a run directory's `summary.json` says was trained: `main (hierarchical)`.
pub fn run_kind(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let task = v.get("task")?.as_str()?;
    let kind = if v.get("hierarchical")?.as_bool()? { "hierarchical" } else { "flat" };
    Some(format!("{task} ({kind})"))
}
