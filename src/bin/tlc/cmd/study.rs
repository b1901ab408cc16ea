//! `tlc study`: a suite of tasks × variants × settings × seeds, trained in parallel and
//! summarised over the seeds (`tlc::runtime::run::study`).

use std::io::Write;
use std::path::Path;

use tlc::runtime::run::study::run_study;
use tlc::Result;

use crate::args::StudyArgs;
use crate::cmd::train::progress_bar;
use crate::{print_line, Outcome};

pub fn run(args: &StudyArgs, out: &mut impl Write) -> Result<Outcome> {
    let bar = progress_bar(0, "runs");
    let progress = |done: usize, all: usize| {
        bar.set_length(all as u64);
        bar.set_position(done as u64);
    };
    let rows = run_study(Path::new(&args.suite), Path::new(&args.out), args.threads, &progress)?;
    bar.finish_and_clear();
    for r in &rows {
        let line = format!(
            "{} {} {}: success {:.2} [{:.2}, {:.2}]",
            r.task,
            r.variant,
            r.settings,
            r.success_mean,
            r.success_interval.0,
            r.success_interval.1
        );
        print_line(out, &line)?;
    }
    print_line(out, &format!("results in {}/results.md", args.out))?;
    Ok(Outcome::Yes)
}
