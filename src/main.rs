//! The `tubewrap` command line.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tubewrap::config::{
    Config, GridConfig, GridKind, ModelConfig, OutputConfig, SceneConfig, SceneKind, Values,
};
use tubewrap::error::{Error, InputError};
use tubewrap::sqp::Settings;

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
    },
    /// Validate a config file without computing anything.
    Check {
        /// The study's TOML file.
        config: PathBuf,
    },
    /// Compute one state from a cold start.
    Solve(SolveArgs),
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
    /// Solver tolerance on the scaled KKT residuals.
    #[arg(long, allow_negative_numbers = true)]
    tol: Option<f64>,
    /// Pin the particle spacing L (tube, chain), in units of R.
    #[arg(long, allow_negative_numbers = true)]
    pin_spacing: Option<f64>,
    /// Drop the hard-sphere bound L ≥ 2R.
    #[arg(long)]
    no_hard_sphere: bool,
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
        let cfg = Config {
            scene: SceneConfig {
                kind: self.scene,
                particles: self.particles,
                pin_spacing: self.pin_spacing,
                hard_sphere: !self.no_hard_sphere,
            },
            model: ModelConfig {
                rho: Values::One(self.rho),
                u: Values::One(self.u),
            },
            grid: GridConfig {
                points: self.points,
                kind: GridKind::Graded,
            },
            solver,
            output: OutputConfig::default(),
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
                other => other,
            }
            .to_string();
            e
        })?;
        Ok(cfg)
    }
}

fn unavailable(kind: SceneKind) -> Error {
    Error::Unavailable(format!(
        "scene `{kind}` is not available in this version of tubewrap ({}): only the solver \
         foundation is built so far",
        env!("CARGO_PKG_VERSION")
    ))
}

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Check { config } => {
            let cfg = Config::load(&config)?;
            let states = cfg.model.rho.values().len() * cfg.model.u.values().len();
            println!(
                "{}: ok: scene {}, {states} state(s), {} points",
                config.display(),
                cfg.scene.kind,
                cfg.grid.points
            );
            Ok(())
        }
        Command::Run { config, out: _ } => {
            let cfg = Config::load(&config)?;
            Err(unavailable(cfg.scene.kind))
        }
        Command::Solve(args) => {
            let cfg = args.config()?;
            let _ = args.json;
            Err(unavailable(cfg.scene.kind))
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
