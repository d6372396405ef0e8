//! The `tubewrap` command line.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tubewrap::config::{
    Config, GridConfig, GridKind, ModelConfig, OutputConfig, SceneConfig, SceneKind, Values,
};
use tubewrap::error::{Error, InputError};
use tubewrap::sqp::Settings;
use tubewrap::study;

#[derive(Parser)]
#[command(
    name = "tubewrap",
    version,
    about = "Membrane wrapping of nanoparticles, alone and in tubes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the study a config file describes.
    Run {
        /// The study's TOML file.
        config: PathBuf,
        /// Output directory (overrides output.dir).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard I of N of the sweep's independent branches (one per ρ), for a
        /// job array: e.g. `--shard $SLURM_ARRAY_TASK_ID/8` with `--out` one directory per
        /// shard; `tubewrap merge` joins them.
        #[arg(long, value_name = "I/N")]
        shard: Option<study::Shard>,
    },
    /// Join the output directories of a sweep's shards into the files one run would write.
    Merge {
        /// The merged output directory.
        #[arg(long)]
        out: PathBuf,
        /// The shards' output directories (every shard 1/N … N/N once).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// Validate a config file without computing anything.
    Check {
        /// The study's TOML file.
        config: PathBuf,
    },
    /// Compute one state from a cold start.
    Solve(SolveArgs),
    /// Compute and draw a figure: fig1 … fig7, chains, constraints.
    Figure {
        /// Which figure.
        name: String,
        /// Output directory (default results/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Args)]
struct SolveArgs {
    /// The arrangement to minimise.
    #[arg(long, value_enum)]
    scene: SceneKind,
    /// Number of particles (chain only).
    #[arg(long)]
    particles: Option<usize>,
    /// Range of the adhesion potential, ρ/R.
    #[arg(long, allow_negative_numbers = true)]
    rho: f64,
    /// Rescaled adhesion energy u = UR²/κ.
    #[arg(long, allow_negative_numbers = true)]
    u: f64,
    /// Number of profile points.
    #[arg(long, default_value_t = GridConfig::default().points)]
    points: usize,
    /// Grid: uniform, or graded towards the contact line.
    #[arg(long, value_enum, default_value_t = GridKind::Uniform)]
    grid: GridKind,
    /// Print one line per SQP iteration on stderr.
    #[arg(long)]
    verbose: bool,
    /// Also solve on the half-resolution grid: extrapolated energy and error bar.
    #[arg(long)]
    error_estimate: bool,
    /// Solver tolerance on the scaled KKT residuals.
    #[arg(long, allow_negative_numbers = true)]
    tol: Option<f64>,
    /// Pin the particle spacing L (tube, chain), in units of R.
    #[arg(long, allow_negative_numbers = true)]
    pin_spacing: Option<f64>,
    /// Drop the hard-sphere bound L ≥ 2R.
    #[arg(long)]
    no_hard_sphere: bool,
    /// Truncation radius of the free membrane (single, chain), in units of R.
    #[arg(long, allow_negative_numbers = true)]
    outer_radius: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

impl SolveArgs {
    /// The one-state study these flags describe, validated like a config file; errors name
    /// the flag.
    fn config(&self) -> Result<Config, InputError> {
        let mut solver = Settings::default();
        if let Some(t) = self.tol {
            solver.tol = t;
        }
        solver.verbose = self.verbose;
        let cfg = Config {
            scene: SceneConfig {
                kind: self.scene,
                particles: self.particles,
                pin_spacing: self.pin_spacing,
                hard_sphere: !self.no_hard_sphere,
                outer_radius: self.outer_radius,
                neck_min: None,
            },
            model: ModelConfig {
                rho: Values::One(self.rho),
                u: Values::One(self.u),
            },
            grid: GridConfig {
                points: self.points,
                kind: self.grid,
            },
            solver,
            output: OutputConfig {
                dir: None,
                error_estimate: self.error_estimate,
            },
            units: None,
        };
        cfg.validate("command line").map_err(|mut e| {
            e.key = match e.key.as_str() {
                "model.rho" => "--rho",
                "model.u" => "--u",
                "grid.points" => "--points",
                "solver.tol" => "--tol",
                "scene.particles" => "--particles",
                "scene.pin_spacing" => "--pin-spacing",
                "scene.outer_radius" => "--outer-radius",
                other => other,
            }
            .to_string();
            e
        })?;
        Ok(cfg)
    }
}

/// Write to standard output; a reader that closed the pipe (`| head`) ends the program
/// quietly.
fn emit(text: &str) -> Result<(), Error> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        r => r.map_err(|e| Error::io("cannot write to standard output", e)),
    }
}

/// The states of a run that are not physical solutions, one line each, and the error that
/// makes the run exit 1 (None if every state is physical).
fn failures(records: &[study::StateRecord]) -> (String, Option<Error>) {
    let bad: Vec<&study::StateRecord> = records.iter().filter(|r| !r.converged()).collect();
    let mut lines = String::new();
    for r in &bad {
        lines += &format!(
            "  ρ = {}, u = {}: {}: {}\n",
            r.rho, r.u, r.status, r.message
        );
    }
    let err = (!bad.is_empty()).then(|| {
        Error::Unavailable(format!(
            "{} of {} states are not physical solutions (listed above; their energy columns \
             are empty)",
            bad.len(),
            records.len()
        ))
    });
    (lines, err)
}

/// Report a finished sweep; an error if a state is not a physical solution.
fn report(what: &str, rep: &study::RunReport, out: &std::path::Path) -> Result<(), Error> {
    let ok = rep.records.iter().filter(|r| r.converged()).count();
    let (lines, err) = failures(&rep.records);
    emit(&format!(
        "{what}: {ok} of {} states physical; {}; results in {}\n{lines}",
        rep.records.len(),
        rep.reuse_line(),
        out.display()
    ))?;
    err.map_or(Ok(()), Err)
}

fn run_config(
    config: PathBuf,
    out: Option<PathBuf>,
    shard: Option<study::Shard>,
) -> Result<(), Error> {
    let cfg = Config::load(&config)?;
    let out = out.or(cfg.output.dir.clone()).unwrap_or_else(|| {
        let base = PathBuf::from("results").join(config.file_stem().unwrap_or_default());
        match shard {
            Some(s) => base.join(format!("shard-{}-of-{}", s.index, s.count)),
            None => base,
        }
    });
    let opts = study::RunOptions {
        out: out.clone(),
        progress: true,
    };
    let rep = study::run_shard(&cfg, &opts, shard)?;
    report(&config.display().to_string(), &rep, &out)
}

fn solve(args: SolveArgs) -> Result<(), Error> {
    let cfg = args.config()?;
    let mut rec =
        study::solve_one(&cfg, args.rho, args.u).map_err(|e| Error::Unavailable(e.to_string()))?;
    rec.checkpoint = None;
    let text = match args.json {
        true => serde_json::to_string_pretty(&rec).expect("records serialise") + "\n",
        false => tubewrap::output::text::state(&rec, cfg.scene.kind),
    };
    emit(&text)?;
    match rec.converged() {
        true => Ok(()),
        false => Err(Error::Unavailable(format!(
            "the state is not a physical solution ({}): {}",
            rec.status, rec.message
        ))),
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Check { config } => {
            let cfg = Config::load(&config)?;
            let states = cfg.model.rho.values().len() * cfg.model.u.values().len();
            emit(&format!(
                "{}: ok: scene {}, {states} state(s), {} points\n",
                config.display(),
                cfg.scene.kind,
                cfg.grid.points
            ))
        }
        Command::Merge { out, shards } => {
            let recs = study::merge(&out, &shards)?;
            let ok = recs.iter().filter(|r| r.converged()).count();
            let (lines, err) = failures(&recs);
            emit(&format!(
                "merged {} shards: {ok} of {} states physical; results in {}\n{lines}",
                shards.len(),
                recs.len(),
                out.display()
            ))?;
            err.map_or(Ok(()), Err)
        }
        Command::Run { config, out, shard } => run_config(config, out, shard),
        Command::Solve(args) => solve(args),
        Command::Figure { name, out } => {
            let out = out.unwrap_or_else(|| PathBuf::from("results").join(&name));
            tubewrap::figures::figure(&name, &out, true)?;
            emit(&format!("{name}: written to {}\n", out.display()))
        }
    }
}

fn main() -> ExitCode {
    // A bug must still end in one readable line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("tubewrap: internal error ({info}); please report it with the command used");
    }));
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tubewrap: error: {e}");
            match e {
                Error::Input(_) => ExitCode::from(2),
                _ => ExitCode::from(1),
            }
        }
    }
}
