//! Every clap type of the command line.

use clap::{Args, Parser, Subcommand};

/// tlc: scTLTL tasks to automata, for temporal-logic-guided reinforcement learning.
///
/// Exit codes: 0 success, 1 a negative answer (a trajectory that does not satisfy its task),
/// 2 bad input or usage.
#[derive(Debug, Parser)]
#[command(name = "tlc", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,

    /// Fail, rather than let an automaton construction (compile, --flat, import, equiv) run
    /// longer than this many seconds; a construction that runs longer than a second shows its
    /// progress on standard error when that is a terminal.
    #[arg(long, global = true, value_name = "SECONDS")]
    pub timeout: Option<f64>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Judge a trajectory: the Boolean verdict and the robustness of a task at t = 0.
    ///
    /// `tlc check SPEC.tl TRACE.csv` or `tlc check -e 'FORMULA' TRACE.csv`. TRACE.csv has a
    /// header row of var names, then one row of numbers per step. Exit 0 when the trajectory
    /// satisfies the task, 1 when it does not.
    Check(CheckArgs),
    /// Compile a spec (or a bare formula) into an FSA artifact (JSON).
    ///
    /// Every task gets its minimal DFA; with `--flat`, the flat composition of the root task is
    /// added and becomes the root.
    Compile(CompileArgs),
    /// Print the sizes of every task's automaton: states, edges, states_total, edges_total.
    Stats(StatsArgs),
    /// Write the automata as Graphviz DOT (one cluster per task).
    Dot(ExportArgs),
    /// Write the automata as HOA v1 (deterministic Büchi view, readable by Spot's tools).
    Hoa(ExportArgs),
    /// Write a task's automaton as a Lomap FSA: the YAML document Lomap's `Fsa.load` reads
    /// (`--format json` for the same structure as JSON).
    Lomap(LomapArgs),
    /// Write a task's automaton as a reward machine (the reward_machines project's text format).
    Rm(ExportArgs),
    /// Train an agent on an FSA-augmented MDP built from an artifact.
    ///
    /// Writes DIR/config.toml (the config used), metrics.csv, summary.json, the learned
    /// policy, and PNG plots: learning_curve.png, trajectories.png and, on the grid,
    /// arrow_maps.png (the greedy sub-policies for automaton states). The grid is learned with
    /// tabular Q-learning by default (--learner q), the particle world with PPO (--learner
    /// ppo, which runs on the grid too; checkpoints, --resume).
    Train(TrainArgs),
    /// Train every task × variant × settings × seed of a suite file and summarise over the
    /// seeds: success rate with a 95% interval, steps to 90% success, the gap to the optimum.
    ///
    /// Writes DIR/results.json, DIR/results.md, a figure per task and every run under
    /// DIR/runs/; a run already there is read, not trained again (resume by running again).
    Study(StudyArgs),
    /// Evaluate a saved PPO run with its deterministic policy (the mean action): success rate
    /// and episode lengths.
    Eval(EvalArgs),
    /// Overlay the learning curves of several runs (episode length mean ± std, and the success
    /// rate, against environment steps) on one PNG.
    Plot(PlotArgs),
    /// Compile the embedded grid spec (hierarchical and flat), train both with the settings
    /// that reach the optimum and then with the paper's for comparison, print a table (a reason
    /// on each row), and write the runs and plots to a folder (their paths printed last).
    Demo(DemoArgs),
    /// Import automata from HOA (every automaton of the stream) or a Lomap-style file.
    ///
    /// Each automaton becomes a task of the artifact, its APs free propositions read from
    /// columns of the same names (`p > 0`). The last one is the root.
    Import(ImportArgs),
    /// Decide whether two automata accept the same trajectories.
    ///
    /// Each of A and B is an artifact (`fsa.json`, the root task, or `fsa.json#TASK`), a spec
    /// (`spec.tl`, `spec.tl#TASK`), a formula (`spot:F(a & XFb)` in Spot's syntax, `tlc:F a`
    /// in tlc's), a HOA file (`aut.hoa`, its first automaton, or `aut.hoa#N`) or a Lomap file
    /// (YAML or JSON). When a HOA
    /// input is read as a Büchi automaton, the two are compared as automata over infinite
    /// words, and the witness is a lasso. Exit 0 when equivalent; otherwise print a shortest trajectory on which
    /// they differ (one valuation per line) and which side accepts it, and exit 1.
    Equiv(EquivArgs),
}

/// Arguments of `tlc hoa` and `tlc lomap`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// An artifact (`fsa.json`) or a spec (`spec.tl`); `-` for stdin.
    #[arg(value_name = "FILE")]
    pub input: String,

    /// Only this task (default for `hoa` and `dot`: the root and every task below it; for
    /// `lomap` and `rm`: the root).
    #[arg(long, value_name = "NAME")]
    pub task: Option<String>,

    /// Where to write (`-` for standard output).
    #[arg(short = 'o', long = "output", value_name = "FILE", default_value = "-")]
    pub output: String,

    #[command(flatten)]
    pub set: SpecArgs,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// Arguments of `tlc lomap`.
#[derive(Debug, Args)]
pub struct LomapArgs {
    #[command(flatten)]
    pub export: ExportArgs,

    /// YAML (what Lomap's loader reads) or JSON (the same structure, sets as sorted arrays).
    #[arg(long, value_enum, default_value_t = LomapFormatArg::Yaml)]
    pub format: LomapFormatArg,
}

/// The spellings of a Lomap file.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum LomapFormatArg {
    /// YAML, the `!Fsa` document of Lomap's `Fsa.load`.
    Yaml,
    /// JSON, the same structure.
    Json,
}

/// The environments.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum EnvArg {
    /// The 9×9 grid of the paper's section 6.1.1.
    Grid,
    /// The particle world of the paper's section 6.1.2.
    Particle,
}

/// The learners.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum LearnerArg {
    /// Tabular Q-learning.
    Q,
    /// PPO with GAE.
    Ppo,
}

/// Arguments of `tlc train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// The environment.
    #[arg(long, value_enum)]
    pub env: EnvArg,

    /// The artifact (`fsa.json`) or a spec to compile on the fly (not needed with --resume:
    /// the run directory keeps its artifact).
    #[arg(long, value_name = "FILE", required_unless_present = "resume")]
    pub fsa: Option<String>,

    /// The task to train on (default: the artifact's root).
    #[arg(long, value_name = "NAME")]
    pub task: Option<String>,

    /// The learner (default: q on the grid, ppo on the particle world; `--algo` is the same).
    #[arg(long, value_enum, visible_alias = "algo")]
    pub learner: Option<LearnerArg>,

    /// A TOML config; a field it leaves out has the world's default (README: the grid's from the
    /// grid study, PPO's Table 1, with guidance in the particle world).
    #[arg(long, value_name = "FILE")]
    pub config: Option<String>,

    /// The seed (overrides the config's).
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,

    /// The run directory.
    #[arg(long, value_name = "DIR")]
    pub out: String,

    /// Continue the PPO run in --out from its last checkpoint (with its saved config, or with
    /// --config if that differs only in `iterations` and `threads`); the finished run is byte
    /// for byte the uninterrupted one.
    #[arg(long)]
    pub resume: bool,

    /// Replace the run already in --out (without it, an existing run is refused: use --resume
    /// to continue a PPO run, or another --out).
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,

    /// Write every training step's reward to FILE as JSON lines: the automaton states before
    /// and after, the root's edge, the sparse and dense terms, and the literal whose
    /// robustness the dense term is.
    #[arg(long, value_name = "FILE")]
    pub trace_rewards: Option<String>,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// Arguments of `tlc eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// A PPO run directory (written by `tlc train --learner ppo`).
    #[arg(value_name = "DIR")]
    pub run: String,

    /// Evaluation episodes (the deterministic policy).
    #[arg(long, value_name = "N", default_value_t = 50)]
    pub episodes: usize,

    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `tlc plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Run directories (each with metrics.csv and summary.json).
    #[arg(value_name = "DIR", required = true)]
    pub runs: Vec<String>,

    /// The PNG to write.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "FILE",
        default_value = "learning_curves.png"
    )]
    pub output: String,

    /// The figure's title.
    #[arg(long, value_name = "TEXT", default_value = "Learning curves")]
    pub title: String,

    /// One curve per kind of run (task, hierarchical or flat, from summary.json) instead of one
    /// per run: the mean of the runs' means, with the standard deviation over all their
    /// episodes (the paper's Figures 6 and 7, over seeds).
    #[arg(long)]
    pub pool: bool,

    /// Replace FILE even when it exists and is not a PNG (such as a run's metrics.csv).
    #[arg(long)]
    pub force: bool,
}

/// Arguments of `tlc study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The suite (TOML; see `studies/grid.toml`).
    #[arg(value_name = "SUITE")]
    pub suite: String,

    /// Where the results, figures and runs go.
    #[arg(long, value_name = "DIR")]
    pub out: String,

    /// Runs trained at once (0: one per core).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
}

/// Arguments of `tlc demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Where the runs and plots go.
    #[arg(long, value_name = "DIR", default_value = "tlc-demo")]
    pub out: String,

    /// Seeds per variant (0, 1, …).
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub seeds: u64,

    /// Replace what an existing, non-empty --out holds (without it, such a directory is
    /// refused, as `tlc train` refuses an existing run).
    #[arg(long)]
    pub force: bool,
}

/// How HOA acceptance is read over finite words.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ReadingArg {
    /// Spot's `--to-finite` convention when the automaton has its shape, Büchi otherwise.
    Auto,
    /// Marked states are final (Spot's `--to-finite`).
    Finite,
    /// A deterministic (generalised) Büchi automaton of a co-safe language.
    Buchi,
}

impl From<ReadingArg> for tlc::hoa::Reading {
    fn from(r: ReadingArg) -> Self {
        match r {
            ReadingArg::Auto => tlc::hoa::Reading::Auto,
            ReadingArg::Finite => tlc::hoa::Reading::Finite,
            ReadingArg::Buchi => tlc::hoa::Reading::Buchi,
        }
    }
}

/// Arguments of `tlc import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// A HOA file or a Lomap file, YAML or JSON (`-` for stdin).
    #[arg(value_name = "FILE")]
    pub input: String,

    /// Where to write the artifact (`-` for standard output).
    #[arg(short = 'o', long = "output", value_name = "FILE", default_value = "-")]
    pub output: String,

    /// How to read HOA acceptance.
    #[arg(long, value_enum, default_value_t = ReadingArg::Auto)]
    pub reading: ReadingArg,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// Arguments of `tlc equiv`.
#[derive(Debug, Args)]
pub struct EquivArgs {
    /// How to read HOA acceptance.
    #[arg(long, value_enum, default_value_t = ReadingArg::Auto)]
    pub reading: ReadingArg,

    /// The first automaton.
    #[arg(value_name = "A")]
    pub a: String,

    /// The second automaton.
    #[arg(value_name = "B")]
    pub b: String,

    /// How Spot's plain `X` is read in a `spot:FORMULA` operand.
    #[arg(long, value_enum, default_value_t = SpotXArg::Strong)]
    pub spot_x: SpotXArg,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// Where a spec comes from: a file, or a bare formula.
#[derive(Debug, Args)]
pub struct SpecInput {
    /// The spec file (`-` for standard input).
    #[arg(value_name = "SPEC", required_unless_present = "formula", conflicts_with = "formula")]
    pub spec: Option<String>,

    /// A bare formula instead of a spec file; undeclared names are free propositions.
    #[arg(short = 'e', long = "expr", value_name = "FORMULA")]
    pub formula: Option<String>,

    #[command(flatten)]
    pub syntax: SyntaxArgs,

    #[command(flatten)]
    pub set: SpecArgs,
}

/// Arguments of `tlc compile`.
#[derive(Debug, Args)]
pub struct CompileArgs {
    #[command(flatten)]
    pub input: SpecInput,

    /// Where to write the artifact (`-` for standard output).
    #[arg(short = 'o', long = "output", value_name = "FILE", default_value = "-")]
    pub output: String,

    /// Add the flat composition of the root task (one DFA over predicates) and make it the root.
    #[arg(long)]
    pub flat: bool,

    /// The root task (default: `main`, or the one task no other task uses).
    #[arg(long, value_name = "NAME")]
    pub task: Option<String>,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// The bound on automaton sizes.
#[derive(Debug, Args)]
pub struct BoundArgs {
    /// Fail, rather than build an automaton with more states than this.
    #[arg(long, value_name = "N", default_value_t = tlc::automaton::DEFAULT_MAX_STATES)]
    pub max_states: usize,
}

/// Arguments of `tlc stats`.
#[derive(Debug, Args)]
pub struct StatsArgs {
    /// An artifact (`fsa.json`) or a spec (`spec.tl`, compiled on the fly); `-` for stdin.
    #[arg(value_name = "FILE")]
    pub input: String,

    /// Print `{"tasks": [{"name", "states", "edges", "states_total", "edges_total"}]}`.
    #[arg(long)]
    pub json: bool,

    #[command(flatten)]
    pub set: SpecArgs,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// Arguments of `tlc check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The spec file or artifact and the trajectory (`SPEC.tl TRACE.csv`, `fsa.json
    /// TRACE.csv`), or only the trajectory with `-e`. Either may be `-` for standard input.
    #[arg(value_name = "FILE", num_args = 1..=2, required = true)]
    pub inputs: Vec<String>,

    /// A bare formula instead of a spec file; undeclared names are free propositions, read
    /// from their column as `p > 0`.
    #[arg(short = 'e', long = "expr", value_name = "FORMULA")]
    pub formula: Option<String>,

    /// The task to judge (default: `main`, or the one task no other task uses).
    #[arg(long, value_name = "NAME")]
    pub task: Option<String>,

    #[command(flatten)]
    pub syntax: SyntaxArgs,

    #[command(flatten)]
    pub spec: SpecArgs,

    /// ρ_max, the robustness of `true`.
    #[arg(long, value_name = "RHO", default_value_t = 100.0)]
    pub rho_max: f64,

    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,

    #[command(flatten)]
    pub bound: BoundArgs,
}

/// How a bare formula (`-e`) is written.
#[derive(Debug, Args)]
pub struct SyntaxArgs {
    /// The syntax of `-e FORMULA`: tlc's own, or Spot's (`XFa`, `X[!]`, `M`, `!(a R b)`, `xor`,
    /// `<->`, ...).
    #[arg(long, value_enum, default_value_t = SyntaxArg::Tlc)]
    pub syntax: SyntaxArg,

    /// With `--syntax spot`, how Spot's plain `X` is read: `strong` (Spot's `X` over infinite
    /// words, judged on good prefixes: tlc's `X`) or `weak` (Spot's LTLf `X`, true at the last
    /// state; accepted only where co-safe, under a negation).
    #[arg(long, value_enum, default_value_t = SpotXArg::Strong)]
    pub spot_x: SpotXArg,
}

/// Formula syntaxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SyntaxArg {
    /// tlc's syntax (grammar/tl.ebnf).
    Tlc,
    /// Spot's LTL syntax.
    Spot,
}

/// Readings of Spot's plain `X`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SpotXArg {
    /// tlc's strong next (Spot's `X` on infinite words).
    Strong,
    /// Spot's LTLf weak next.
    Weak,
}

impl SyntaxArgs {
    /// An error unless the options are the defaults: they describe `-e FORMULA`, and a spec
    /// file is always in tlc's syntax.
    pub fn only_with_formula(&self) -> tlc::Result<()> {
        if self.syntax == SyntaxArg::Spot || self.spot_x == SpotXArg::Weak {
            return Err(tlc::Error::new(
                tlc::ErrorKind::Usage,
                "--syntax and --spot-x apply to a bare formula (-e); a spec file is in tlc's syntax",
            )
            .with_help("give the formula with -e, or write it in tlc's syntax in the spec"));
        }
        Ok(())
    }

    /// Parses and lowers the bare formula `text` in this syntax.
    pub fn load(&self, text: &str) -> tlc::Result<tlc::logic::Spec> {
        let source = tlc::span::Source::new("<formula>", text);
        match self.syntax {
            SyntaxArg::Tlc => tlc::load_formula(&source),
            SyntaxArg::Spot => tlc::load_spot_formula(
                &source,
                match self.spot_x {
                    SpotXArg::Strong => tlc::syntax::spot::NextReading::Strong,
                    SpotXArg::Weak => tlc::syntax::spot::NextReading::Weak,
                },
            ),
        }
    }
}

/// Options shared by the subcommands that read a spec.
#[derive(Debug, Args)]
pub struct SpecArgs {
    /// Override a constant of the spec, e.g. `--set th=2` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}
