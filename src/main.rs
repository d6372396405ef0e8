//! The `tubewrap` command line.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use tubewrap::config::{
    Config, GridConfig, GridKind, ModelInput, OutputConfig, SceneConfig, SceneKind, Study, Units,
    Values,
};
use tubewrap::error::{Error, InputError};
use tubewrap::sqp::Settings;
use tubewrap::study;
use tubewrap::study::budget::Estimate;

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
    /// Run the study a config file describes: its sweeps, derived quantities and panels.
    Run {
        /// The study's TOML file.
        config: PathBuf,
        /// Output directory (overrides output.dir).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard I of N of a one-sweep config's independent branches (one per ρ),
        /// for a job array: e.g. `--shard $SLURM_ARRAY_TASK_ID/8` with `--out` one directory
        /// per shard; `tubewrap merge` joins them.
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
    /// Compute and draw the figure a config describes (configs/fig1.toml … fig7.toml,
    /// chains.toml, constraints.toml, convergence.toml).
    Figure {
        /// The figure's TOML file.
        config: PathBuf,
        /// Output directory (default results/<config name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write results/README.md: an introduction and every figure folder's README.
    Index {
        /// The results folder.
        #[arg(default_value = "results")]
        results: PathBuf,
    },
    /// Print the config reference (every key, its default, range and scenes) as markdown.
    Reference,
    /// Where the equilibrium changes as u grows, per ρ: the single particle's branches (from
    /// weak wrapping, and a deeply wrapped one where it coexists) are followed over u = 0.5 …
    /// 12 and every line is bracketed to 1e-3 by bisecting with the lower of the branches;
    /// with --scene tube or chain also its own lines. A line that does not exist in the range
    /// says why (table: the lines below it; --json: `absent`).
    #[command(after_long_help = transitions_help())]
    Transitions(TransitionsArgs),
}

#[derive(Args)]
struct TransitionsArgs {
    /// The scene whose transitions are added to the single particle's.
    #[arg(long, value_enum, default_value_t = SceneKind::Single)]
    scene: SceneKind,
    /// Number of particles (chain only).
    #[arg(long)]
    particles: Option<usize>,
    /// Range(s) of the adhesion potential ρ/R, e.g. `--rho 0.03,0.1`.
    #[arg(
        long,
        required = true,
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    rho: Vec<f64>,
    /// Number of profile points.
    #[arg(long, default_value_t = GridConfig::default().points)]
    points: usize,
    /// Bilayer thickness(es) t, the floor of every neck, in units of R (default 0.005), e.g.
    /// `--membrane-thickness 0.005,0.1`.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    membrane_thickness: Vec<f64>,
    /// Membrane tension(s) σ̃ = σR²/κ (default 0: tensionless), e.g. `--sigma 0,0.5,1`.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    sigma: Vec<f64>,
    /// The particles' aspect(s) α = a/b: prolate spheroids, long axis along the axis
    /// (default 1: spheres), e.g. `--aspect 1,2`.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    aspect: Vec<f64>,
    /// Spontaneous curvature m̃ = mR of every config (default 0).
    #[arg(long, allow_negative_numbers = true)]
    spontaneous_curvature: Option<f64>,
    /// Grid: uniform, or graded towards the contact line (single particle only).
    #[arg(long, value_enum, default_value_t = GridKind::Uniform)]
    grid: GridKind,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The values of a list flag, or its default (None) where it is not given.
fn or_default(values: &[f64]) -> Vec<Option<f64>> {
    match values.is_empty() {
        true => vec![None],
        false => values.iter().copied().map(Some).collect(),
    }
}

impl TransitionsArgs {
    /// The configs these flags describe, one per (t, σ̃, α) of the lists (u is not used),
    /// each validated; errors name the flag.
    fn configs(&self) -> Result<Vec<Config>, InputError> {
        let mut out = Vec::new();
        for t in or_default(&self.membrane_thickness) {
            for sigma in or_default(&self.sigma) {
                for aspect in or_default(&self.aspect) {
                    out.push(self.config(t, sigma, aspect)?);
                }
            }
        }
        Ok(out)
    }

    /// The config of one (t, σ̃, α), validated.
    fn config(
        &self,
        membrane_thickness: Option<f64>,
        sigma: Option<f64>,
        aspect: Option<f64>,
    ) -> Result<Config, InputError> {
        let cfg = Config {
            scene: SceneConfig {
                kind: self.scene,
                particles: self.particles.map(|n| Values::One(n as f64)),
                pin_spacing: None,
                outer_radius: None,
            },
            model: tubewrap::config::ModelConfig {
                rho: Values::List(self.rho.clone()),
                u: Values::One(1.0),
                membrane_thickness: membrane_thickness.map(Values::One),
                sigma: sigma.map(Values::One),
                repulsion: None,
                aspect: aspect.map(Values::One),
                spontaneous_curvature: self.spontaneous_curvature.map(Values::One),
            },
            grid: GridConfig {
                points: self.points,
                kind: self.grid,
            },
            solver: Settings::default(),
            output: OutputConfig::default(),
            units: None,
        };
        cfg.validate("command line").map_err(|mut e| {
            e.key = flag_of(&e.key).to_string();
            e
        })?;
        Ok(cfg)
    }
}

/// What each line of `transitions` means (its `--help`).
fn transitions_help() -> String {
    use tubewrap::scene::transitions::Line;
    let lines = Line::SINGLE.into_iter().chain(Line::SCENE);
    let text: Vec<String> = lines
        .map(|l| {
            let key = match l {
                Line::FoldScene => "u_fold_<scene>",
                l => l.key(),
            };
            format!("  {key:<18} {}", l.meaning())
        })
        .collect();
    format!("The lines:\n{}", text.join("\n"))
}

fn transitions(args: TransitionsArgs) -> Result<(), Error> {
    let cfgs = args.configs()?;
    let (ok, bad): (Vec<_>, Vec<_>) = cfgs
        .iter()
        .flat_map(study::transitions::run)
        .partition(Result::is_ok);
    let ts: Vec<_> = ok.into_iter().flatten().collect();
    emit(&match args.json {
        true => {
            let v = study::transitions::json(&ts, args.scene);
            serde_json::to_string_pretty(&v).expect("transitions serialise") + "\n"
        }
        false => study::transitions::table(&ts, args.scene),
    })?;
    let bad: Vec<String> = bad.into_iter().filter_map(Result::err).collect();
    match bad.is_empty() {
        true => Ok(()),
        false => Err(Error::Unavailable(bad.join("; "))),
    }
}

#[derive(Args)]
struct SolveArgs {
    /// The arrangement to minimise.
    #[arg(long, value_enum)]
    scene: SceneKind,
    /// Number of particles (chain only).
    #[arg(long)]
    particles: Option<usize>,
    /// Range of the adhesion potential, ρ/R (or --range-nm with units).
    #[arg(long, allow_negative_numbers = true)]
    rho: Option<f64>,
    /// Rescaled adhesion energy u = UR²/κ (or --adhesion-kt-per-nm2 with units).
    #[arg(long, allow_negative_numbers = true)]
    u: Option<f64>,
    /// Range of the adhesion potential in nm (needs --radius-nm and --kappa-kt).
    #[arg(long, allow_negative_numbers = true)]
    range_nm: Option<f64>,
    /// Adhesion energy per area U in k_BT/nm² (needs --radius-nm and --kappa-kt).
    #[arg(long, allow_negative_numbers = true)]
    adhesion_kt_per_nm2: Option<f64>,
    /// Particle radius R in nm: physical inputs and outputs.
    #[arg(long, allow_negative_numbers = true)]
    radius_nm: Option<f64>,
    /// Bending rigidity κ in k_BT.
    #[arg(long, allow_negative_numbers = true)]
    kappa_kt: Option<f64>,
    /// Temperature in K (converts --sigma-mn-per-m with --kappa-kt).
    #[arg(long, allow_negative_numbers = true)]
    temperature_k: Option<f64>,
    /// Membrane tension σ in mN/m (needs --radius-nm, --kappa-kt and --temperature-k).
    #[arg(long, allow_negative_numbers = true)]
    sigma_mn_per_m: Option<f64>,
    /// Spontaneous curvature m̃ = mR (default 0; > 0: the membrane curves around the
    /// particles).
    #[arg(long, allow_negative_numbers = true)]
    spontaneous_curvature: Option<f64>,
    /// Spontaneous curvature m in 1/nm (needs --radius-nm and --kappa-kt).
    #[arg(long, allow_negative_numbers = true)]
    spontaneous_curvature_per_nm: Option<f64>,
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
    /// Truncation radius of the free membrane (single, chain), in units of R.
    #[arg(long, allow_negative_numbers = true)]
    outer_radius: Option<f64>,
    /// Bilayer thickness t, the floor of every neck, in units of R (default 0.005).
    #[arg(long, allow_negative_numbers = true)]
    membrane_thickness: Option<f64>,
    /// Membrane tension σ̃ = σR²/κ (default 0: tensionless).
    #[arg(long, allow_negative_numbers = true)]
    sigma: Option<f64>,
    /// Strength ε (κ) of the screened repulsion ε e^(−s/λ_D) between particles on their gap s
    /// (tube, chain; with --repulsion-range).
    #[arg(long, allow_negative_numbers = true, requires = "repulsion_range")]
    repulsion_strength: Option<f64>,
    /// Its range λ_D (R).
    #[arg(long, allow_negative_numbers = true, requires = "repulsion_strength")]
    repulsion_range: Option<f64>,
    /// The particles' aspect α = a/b: prolate spheroids, long axis along the axis (default 1:
    /// spheres).
    #[arg(long, allow_negative_numbers = true)]
    aspect: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The flag a config key is given by on the command line.
fn flag_of(key: &str) -> &str {
    match key {
        "model.rho" => "--rho",
        "model.u" => "--u",
        "model.range_nm" => "--range-nm",
        "model.U_kT_per_nm2" => "--adhesion-kt-per-nm2",
        "units.radius_nm" => "--radius-nm",
        "units.kappa_kT" => "--kappa-kt",
        "grid.points" => "--points",
        "grid.kind" => "--grid",
        "solver.tol" => "--tol",
        "scene.particles" => "--particles",
        "scene.pin_spacing" => "--pin-spacing",
        "scene.outer_radius" => "--outer-radius",
        "model.membrane_thickness" => "--membrane-thickness",
        "model.sigma" => "--sigma",
        "model.sigma_mN_per_m" => "--sigma-mn-per-m",
        "model.repulsion.strength" => "--repulsion-strength",
        "model.repulsion.range" => "--repulsion-range",
        "model.repulsion" => "--repulsion-strength/--repulsion-range",
        "model.aspect" => "--aspect",
        "model.spontaneous_curvature" => "--spontaneous-curvature",
        "model.spontaneous_curvature_per_nm" => "--spontaneous-curvature-per-nm",
        "units.temperature_K" => "--temperature-k",
        other => other,
    }
}

impl SolveArgs {
    fn units(&self) -> Option<Units> {
        let given = self.radius_nm.is_some() || self.kappa_kt.is_some();
        given.then(|| Units {
            radius_nm: self.radius_nm.unwrap_or(f64::NAN),
            kappa_kT: self.kappa_kt,
            kappa_J: None,
            temperature_K: self.temperature_k,
        })
    }

    /// The one-state study these flags describe, validated like a config file; errors name
    /// the flag.
    fn config(&self) -> Result<Config, InputError> {
        let name = "command line";
        let flag = |mut e: InputError| {
            e.key = flag_of(&e.key).to_string();
            e
        };
        let mut solver = Settings::default();
        if let Some(t) = self.tol {
            solver.tol = t;
        }
        solver.verbose = self.verbose;
        let units = self.units();
        let model = ModelInput {
            rho: self.rho.map(Values::One),
            u: self.u.map(Values::One),
            range_nm: self.range_nm.map(Values::One),
            U_kT_per_nm2: self.adhesion_kt_per_nm2.map(Values::One),
            membrane_thickness: self.membrane_thickness.map(Values::One),
            sigma: self.sigma.map(Values::One),
            sigma_mN_per_m: self.sigma_mn_per_m.map(Values::One),
            spontaneous_curvature: self.spontaneous_curvature.map(Values::One),
            spontaneous_curvature_per_nm: self.spontaneous_curvature_per_nm.map(Values::One),
            repulsion: self.repulsion_strength.zip(self.repulsion_range).map(
                |(strength, range)| tubewrap::config::RepulsionFile {
                    strength: Values::One(strength),
                    range: Some(Values::One(range)),
                    range_nm: None,
                },
            ),
            aspect: self.aspect.map(Values::One),
        };
        let model = model
            .resolve(name, "model.", units.as_ref())
            .map_err(flag)?;
        let cfg = Config {
            scene: SceneConfig {
                kind: self.scene,
                particles: self.particles.map(|n| Values::One(n as f64)),
                pin_spacing: self.pin_spacing.map(Values::One),
                outer_radius: self.outer_radius,
            },
            model,
            grid: GridConfig {
                points: self.points,
                kind: self.grid,
            },
            solver,
            output: OutputConfig {
                error_estimate: self.error_estimate,
                ..OutputConfig::default()
            },
            units,
        };
        cfg.validate(name).map_err(flag)?;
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

/// The states of a run that are not certified physical solutions, one line each, and the
/// error that makes the run exit 1 (None if every state is physical; a stalled state keeps
/// its numbers and is listed without failing the run).
fn failures<'a>(
    records: impl IntoIterator<Item = &'a study::StateRecord>,
) -> (String, Option<Error>) {
    let mut total = 0;
    let bad: Vec<&study::StateRecord> = records
        .into_iter()
        .inspect(|_| total += 1)
        .filter(|r| !r.converged())
        .collect();
    let mut lines = String::new();
    for r in &bad {
        lines += &format!(
            "  ρ = {}, u = {}: {}: {}\n",
            r.rho, r.u, r.status, r.message
        );
    }
    // (Stalled states keep their numbers: flagged above, not failures.)
    let bad: Vec<_> = bad.into_iter().filter(|r| !r.is_result()).collect();
    let err = (!bad.is_empty()).then(|| {
        Error::Unavailable(format!(
            "{} of {} states are not physical solutions (listed above; their energy columns \
             are empty)",
            bad.len(),
            total
        ))
    });
    (lines, err)
}

/// How many of `records` are physical, with the stalled ones among them named.
fn physical(records: &[study::StateRecord]) -> String {
    let ok = records.iter().filter(|r| r.is_result()).count();
    let stalled = ok - records.iter().filter(|r| r.converged()).count();
    match stalled {
        0 => ok.to_string(),
        s => format!("{ok} ({s} stalled: listed below, numbers kept)"),
    }
}

/// Report a finished sweep; an error if a state is not a physical solution.
fn report(what: &str, rep: &study::RunReport, out: &std::path::Path) -> Result<(), Error> {
    let (lines, err) = failures(&rep.records);
    emit(&format!(
        "{what}: {} of {} states physical; {}; results in {}\n{lines}",
        physical(&rep.records),
        rep.records.len(),
        rep.reuse_line(),
        out.display()
    ))?;
    err.map_or(Ok(()), Err)
}

/// The output directory: the flag's, the config's, or results/<config name>[/shard-I-of-N].
fn out_dir(
    config: &std::path::Path,
    out: Option<PathBuf>,
    dir: Option<PathBuf>,
    shard: Option<study::Shard>,
) -> PathBuf {
    out.or(dir).unwrap_or_else(|| {
        let base = PathBuf::from("results").join(config.file_stem().unwrap_or_default());
        match shard {
            Some(s) => base.join(format!("shard-{}-of-{}", s.index, s.count)),
            None => base,
        }
    })
}

/// Refuse a study past its limits before any work (`output.max_states`, `output.max_hours`),
/// with its estimate.
fn admit(s: &Study, config: &std::path::Path, shard: Option<study::Shard>) -> Result<(), Error> {
    let name = config.display().to_string();
    match Estimate::of_study(s, shard).refusal(&s.output, &name) {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

fn run_config(
    config: PathBuf,
    out: Option<PathBuf>,
    shard: Option<study::Shard>,
) -> Result<(), Error> {
    let s = Study::load(&config)?;
    admit(&s, &config, shard)?;
    let out = out_dir(&config, out, s.output.dir.clone(), shard);
    let what = config.display().to_string();
    if s.one_sweep {
        let opts = study::RunOptions {
            out: out.clone(),
            progress: true,
        };
        let rep = study::run_shard(&s.sweeps[0].config, &opts, shard)?;
        return report(&what, &rep, &out);
    }
    if shard.is_some() {
        let why = "--shard splits one sweep's branches: shard a one-sweep config";
        return Err(Error::Unavailable(why.into()));
    }
    let rep = tubewrap::figures::figure(&s, &out, true)?;
    let mut first_err = None;
    for (name, r) in &rep.sweeps {
        if let Err(e) = report(&format!("{what}: sweep {name}"), r, &out.join(name)) {
            first_err.get_or_insert(e);
        }
    }
    first_err.map_or(Ok(()), Err)
}

fn solve(args: SolveArgs) -> Result<(), Error> {
    let cfg = args.config()?;
    let mut rec = study::solve_one(&cfg, cfg.model.rho.values()[0], cfg.model.u.values()[0])
        .map_err(|e| Error::Unavailable(e.to_string()))?;
    rec.checkpoint = None;
    let text = match args.json {
        true => serde_json::to_string_pretty(&rec).expect("records serialise") + "\n",
        false => tubewrap::study::text::state(&rec, cfg.scene.kind, cfg.units.as_ref()),
    };
    emit(&text)?;
    match rec.is_result() {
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
            let s = Study::load(&config)?;
            let mut text = String::new();
            let file = config.display();
            for sw in &s.sweeps {
                let c = &sw.config;
                let states = c.count();
                let (kind, points, name) = (c.scene.kind, c.grid.points, &sw.name);
                let cost = Estimate::of(c, None).describe();
                let line = format!(
                    "sweep {name}: scene {kind}, {states} state(s), {points} points, {cost}"
                );
                text += &format!("{file}: ok: {line}\n");
            }
            let (d, p) = (s.derived.len(), s.panel_count());
            if d + p > 0 {
                text += &format!("{file}: ok: {d} derived quantities, {p} panels\n");
            }
            emit(&text)?;
            admit(&s, &config, None)
        }
        Command::Merge { out, shards } => {
            let recs = study::merge(&out, &shards)?;
            let (lines, err) = failures(&recs);
            emit(&format!(
                "merged {} shards: {} of {} states physical; results in {}\n{lines}",
                shards.len(),
                physical(&recs),
                recs.len(),
                out.display()
            ))?;
            err.map_or(Ok(()), Err)
        }
        Command::Run { config, out, shard } => run_config(config, out, shard),
        Command::Solve(args) => solve(args),
        Command::Figure { config, out } => {
            let s = Study::load(&config)?;
            admit(&s, &config, None)?;
            let out = out_dir(&config, out, s.output.dir.clone(), None);
            let rep = tubewrap::figures::figure(&s, &out, true)?;
            let (lines, _) = failures(rep.sweeps.iter().flat_map(|(_, r)| &r.records));
            emit(&format!(
                "{}: written to {}\n{lines}",
                config.display(),
                out.display()
            ))
        }
        Command::Index { results } => {
            tubewrap::figures::index(&results, INDEX_INTRO)?;
            emit(&format!(
                "{}: written\n",
                results.join("README.md").display()
            ))
        }
        Command::Reference => emit(&tubewrap::config::reference::markdown()),
        Command::Transitions(args) => transitions(args),
    }
}

/// The introduction of results/README.md.
const INDEX_INTRO: &str = "# results/\n\nFigures and tables written by `make figures`, one folder per \
figure config (`configs/<name>.toml`): each panel's plot (SVG and PNG, 300 dpi at a single \
column's width) beside the data it plots (`<panel>.csv`); each sweep's tables in a subfolder \
(`results.csv` and `summary.json` with the config, the identity and fingerprint of the settings, per-state status, \
and the data dictionary; wall times in `timings.json`, not committed, so a rerun that \
reproduces every number leaves the tables unchanged; the profiles and densities a panel plots are in that panel's CSV); \
derived quantities as `<name>.csv`. Regenerated whenever the \
numbers change; `checkpoint.jsonl` files (what an interrupted run resumes from) are not \
committed. Below, each folder's captions and the meaning and unit of every column.\n";

fn main() -> ExitCode {
    // A bug must still end in one readable line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        tubewrap::diag!(
            "tubewrap: internal error ({info}); please report it with the command used"
        );
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return clap_exit(&e),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tubewrap::diag!("tubewrap: error: {e}");
            match e {
                Error::Input(_) => ExitCode::from(2),
                _ => ExitCode::from(1),
            }
        }
    }
}

/// What clap says for `--help`, `--version` or a bad command line, and its exit code; 1 if
/// help or version cannot be written (help that went nowhere is not a success), a bad
/// command line's code whether or not its message could be.
fn clap_exit(e: &clap::Error) -> ExitCode {
    use std::io::Write as _;
    let written = e.print().and_then(|()| match e.use_stderr() {
        true => std::io::stderr().flush(),
        false => std::io::stdout().flush(),
    });
    match written {
        Ok(()) => ExitCode::from(e.exit_code() as u8),
        Err(err) if err.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(_) if e.use_stderr() => ExitCode::from(e.exit_code() as u8),
        Err(_) => ExitCode::from(1),
    }
}
