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
        Command::Merge { out, shards } => {
            let recs = study::merge(&out, &shards)?;
            let ok = recs.iter().filter(|r| r.converged()).count();
            println!(
                "merged {} shards: {ok} of {} states converged; results in {}",
                shards.len(),
                recs.len(),
                out.display()
            );
            Ok(())
        }
        Command::Run { config, out, shard } => {
            let cfg = Config::load(&config)?;
            let out = out.or(cfg.output.dir.clone()).unwrap_or_else(|| {
                let base = PathBuf::from("results").join(config.file_stem().unwrap_or_default());
                match shard {
                    Some(s) => base.join(format!("shard-{}-of-{}", s.index, s.count)),
                    None => base,
                }
            });
            let recs = study::run_shard(
                &cfg,
                &study::RunOptions {
                    out: out.clone(),
                    progress: true,
                },
                shard,
            )?;
            let ok = recs.iter().filter(|r| r.converged()).count();
            println!(
                "{}: {ok} of {} states converged; results in {}",
                config.display(),
                recs.len(),
                out.display()
            );
            for r in recs.iter().filter(|r| !r.converged()) {
                println!("  ρ = {}, u = {}: {}: {}", r.rho, r.u, r.status, r.message);
            }
            Ok(())
        }
        Command::Solve(args) => {
            let cfg = args.config()?;
            let mut rec = study::solve_one(&cfg, args.rho, args.u)
                .map_err(|e| Error::Unavailable(e.to_string()))?;
            rec.checkpoint = None;
            if args.json {
                let json = serde_json::to_string_pretty(&rec).expect("records serialise");
                println!("{json}");
            } else {
                print_state(&rec);
            }
            if rec.converged() {
                Ok(())
            } else {
                Err(Error::Unavailable(format!(
                    "the state did not converge: {}",
                    rec.message
                )))
            }
        }
        Command::Figure { name, out } => {
            let out = out.unwrap_or_else(|| PathBuf::from("results").join(&name));
            tubewrap::figures::figure(&name, &out, true)?;
            println!("{name}: written to {}", out.display());
            Ok(())
        }
    }
}

fn print_state(r: &study::StateRecord) {
    let o = &r.observed;
    let scene = match (&o.chain, o.spacing) {
        (Some(c), _) => format!(
            "chain of {} particles (energies of the whole chain)",
            c.particles
        ),
        (None, Some(_)) => "tube (energies per particle)".to_string(),
        _ => "single".to_string(),
    };
    println!(
        "scene {scene}, rho = {}, u = {}, {} points",
        r.rho, r.u, r.points
    );
    println!(
        "status     {} ({}), {} iterations, {:.3} s",
        r.status, r.message, r.iterations, r.time_s
    );
    match &r.error {
        Some(e) => println!(
            "E          {:.6}  (extrapolated {:.6} ± {:.1e}, from {} points: {:.6})",
            r.energy, e.extrapolated, e.error_bar, e.half_points, e.half_energy
        ),
        None => println!("E          {:.6}", r.energy),
    }
    println!("E_be       {:.6}", o.bending);
    println!("E_ad       {:.6}", o.adhesion);
    println!(
        "wrapped    {:.4} (first order in the grid spacing)",
        o.wrapped_fraction
    );
    if let Some(a) = o.contact_angle {
        println!("contact    polar angle {a:.2}°");
    }
    if let Some(n) = o.neck_radius {
        println!("neck       r = {n:.4}");
    }
    if let Some(l) = o.spacing {
        println!(
            "spacing    L = {l:.6}{}",
            o.branch
                .map(|b| format!(" ({} branch)", b.name()))
                .unwrap_or_default()
        );
    }
    if let Some(f) = o.contact_force {
        println!("held L     dE/dL = {f:.6} (at L = 2R: the force between neighbours)");
    }
    if let Some(c) = &o.chain {
        println!("E/n        {:.6}", c.energy_per_particle);
        for (k, l) in c.spacings.iter().enumerate() {
            let held = c.contact_forces[k]
                .map(|f| format!(", held: dE/dL = {f:.6}"))
                .unwrap_or_default();
            println!("spacing    L_{} = {l:.6}{held}", k + 1);
        }
        let w: Vec<String> = c
            .wrapped_fractions
            .iter()
            .map(|w| format!("{w:.4}"))
            .collect();
        println!("wrapped    {} (each particle)", w.join(", "));
        let n: Vec<String> = c.necks.iter().map(|w| format!("{w:.4}")).collect();
        println!(
            "necks      {} (between neighbours, then the exit)",
            n.join(", ")
        );
    }
    println!("charts     {}", o.charts);
    if r.active.is_empty() {
        println!("active     none");
    }
    for a in &r.active {
        println!(
            "active     {} ({}), multiplier {:.4e}",
            a.name, a.kind, a.multiplier
        );
    }
    if !r.wrapping_limits.is_empty() {
        let n = r.wrapping_limits.len();
        let shown = r.wrapping_limits[..n.min(6)].join(", ");
        let more = if n > 6 {
            format!(", … ({n} rows in all; --json lists them)")
        } else {
            String::new()
        };
        println!("warning    on a wrapping limit: {shown}{more}");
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
