//! Figures from study configs: `tubewrap figure configs/fig5.toml` runs the study's sweeps
//! and derived quantities (through [`crate::study`], so they resume and record how they were
//! obtained), then draws each `[[panel]]` as `<name>.svg`/`<name>.png` beside `<name>.csv`,
//! the data it plots, and writes `README.md` with the captions and the data dictionary. The
//! numbers — which sweeps, states, ranges — are in the config; the panel kinds are here.

mod chains;
mod constraints;
pub mod convergence;
mod curves;
mod diagram;
mod gain;
mod limit;
mod phases;
mod profiles;
mod readme;
mod regions;
pub mod views;

pub use readme::index;

use crate::config::Study;
use crate::config::panel::{Panel, PanelConfig};
use crate::error::Error;
use crate::output::PlotError;
use crate::output::plot::Plot;
use crate::scene::observe::Observed;
use crate::study::{StateRecord, StudyReport, run_study_locked};
use std::path::Path;

/// What a panel draws from: the study, its results and where to write.
pub(crate) struct Ctx<'a> {
    pub study: &'a Study,
    pub report: &'a StudyReport,
    pub out: &'a Path,
}

/// A record of a physical solution, with its numbers at hand (the record's other fields
/// through `Deref`).
#[derive(Clone, Copy)]
pub(crate) struct Solved<'a> {
    rec: &'a StateRecord,
    pub energy: f64,
    pub observed: &'a Observed,
}

impl<'a> Solved<'a> {
    /// The particles' shape of the state.
    pub fn particle(&self) -> crate::physics::Particle {
        crate::physics::Particle::spheroid(self.rec.aspect)
    }

    pub fn of(rec: &'a StateRecord) -> Option<Self> {
        let v = rec.values.as_ref().filter(|_| rec.is_result())?;
        Some(Self {
            rec,
            energy: v.energy,
            observed: &v.observed,
        })
    }

    /// The best energy: extrapolated where the state has an error estimate.
    pub fn best_energy(&self) -> f64 {
        self.rec
            .error
            .as_ref()
            .map_or(self.energy, |e| e.extrapolated)
    }

    pub fn error_bar(&self) -> Option<f64> {
        self.rec.error.as_ref().map(|e| e.error_bar)
    }
}

impl std::ops::Deref for Solved<'_> {
    type Target = StateRecord;
    fn deref(&self) -> &StateRecord {
        self.rec
    }
}

impl Ctx<'_> {
    /// The physical states of sweep `sweep` at ρ (all ρ if None).
    pub fn states(&self, sweep: &str, rho: Option<f64>) -> Vec<Solved<'_>> {
        let recs = self.report.records(sweep);
        let at = |r: &&StateRecord| rho.is_none_or(|rho| r.rho == rho);
        recs.iter().filter(at).filter_map(Solved::of).collect()
    }

    /// The physical state (ρ, u) of `sweep` (ρ None: the sweep's first), with a warning
    /// on stderr if the sweep has it but it is not a physical solution.
    pub fn state(&self, sweep: &str, rho: Option<f64>, u: f64) -> Option<Solved<'_>> {
        let rho = rho.or_else(|| self.first_rho(sweep))?;
        let rec = self
            .report
            .records(sweep)
            .iter()
            .find(|r| r.rho == rho && r.u == u)?;
        let s = Solved::of(rec);
        if s.is_none() {
            crate::diag!(
                "figure: sweep `{sweep}` at ρ = {rho}, u = {u} is {}: not drawn",
                rec.status
            );
        }
        s
    }

    /// The first ρ of a sweep.
    pub fn first_rho(&self, sweep: &str) -> Option<f64> {
        let s = self.study.sweep(sweep)?;
        s.config.model.rho.values().first().copied()
    }

    /// The ρ values of a sweep, or those listed.
    pub fn rhos(&self, sweep: &str, listed: &Option<Vec<f64>>) -> Vec<f64> {
        match listed {
            Some(r) => r.clone(),
            None => self
                .study
                .sweep(sweep)
                .map_or(Vec::new(), |s| s.config.model.rho.values()),
        }
    }

    /// Write a plot as `<name>.svg` and `<name>.png`.
    pub fn plot(&self, name: &str, plot: &Plot) -> Result<(), Error> {
        plot.write(&self.out.join(name)).map_err(plot_err)
    }

    /// Write a panel's data as `<name>.csv`.
    pub fn csv(&self, name: &str, csv: &crate::output::Csv) -> Result<(), Error> {
        let p = self.out.join(format!("{name}.csv"));
        csv.write(&p)
            .map_err(|e| Error::io(format!("cannot write {}", p.display()), e))
    }
}

pub(crate) fn plot_err(e: PlotError) -> Error {
    Error::io("cannot draw a plot", std::io::Error::other(e))
}

/// Draw one panel.
fn draw(n: &PanelConfig, ctx: &Ctx) -> Result<(), Error> {
    match &n.kind {
        Panel::Potential => curves::potential(ctx, n),
        Panel::Curves {
            sweep,
            y,
            x,
            rho,
            lines,
        } => curves::curves(ctx, n, (sweep, *x, *y), rho, lines),
        Panel::Derived {
            derived,
            x,
            rho,
            lines,
        } => curves::derived(ctx, n, (derived, *x), rho, lines),
        Panel::Profiles {
            sweep,
            rho,
            u,
            r_max,
        } => profiles::profiles(ctx, n, sweep, *rho, u, *r_max),
        Panel::Densities {
            sweep,
            density,
            rho,
            u,
            z_max,
            lines,
        } => profiles::densities(ctx, n, sweep, *density, (rho, u), *z_max, lines),
        Panel::Views3d { states } => views::views(ctx, n, states),
        Panel::ChainEnergy {
            chains,
            single,
            tube,
            u,
            rho,
        } => chains::energy(ctx, n, chains, (single, tube), u, *rho, false),
        Panel::ChainIncrement {
            chains,
            single,
            tube,
            u,
            rho,
        } => chains::energy(ctx, n, chains, (single, tube), u, *rho, true),
        Panel::ChainSpacings { chains, u, rho } => chains::spacings(ctx, n, chains, u, *rho),
        other => draw_study(other, n, ctx),
    }
}

/// Draw a panel of the kinds that compute their own states or compare studies: tables of
/// constraints, interactions, convergence, comparisons, and the diagrams.
fn draw_study(kind: &Panel, n: &PanelConfig, ctx: &Ctx) -> Result<(), Error> {
    match kind {
        Panel::ConstraintTable { sweeps, u } => constraints::table(ctx, n, sweeps, u),
        Panel::Interaction {
            sweep,
            free,
            rho,
            l_max,
        } => constraints::interaction(ctx, n, (sweep, free), *rho, *l_max),
        Panel::Bound { sweep, rho } => constraints::bound(ctx, n, sweep, rho),
        Panel::Convergence {
            u,
            points,
            tolerances,
            tolerance_points,
            cases,
        } => convergence::convergence(ctx, n, *u, points, (tolerances, *tolerance_points), cases),
        Panel::Phases { .. } | Panel::Gain { .. } | Panel::Transitions { .. } => {
            draw_diagram(kind, n, ctx)
        }
        Panel::Compare {
            sweeps,
            labels,
            y,
            rho,
            lines,
        } => curves::compare(ctx, n, (sweeps, labels), *y, *rho, lines),
        Panel::CompareDerived {
            derived,
            labels,
            rho,
            lines,
        } => curves::compare_derived(ctx, n, (derived, labels), *rho, lines),
        Panel::Scan {
            sweeps,
            x,
            y,
            u,
            rho,
            lines,
        } => curves::scan(ctx, n, (sweeps, x), *y, (*u, rho), lines),
        Panel::ScanDerived {
            derived,
            x,
            u,
            rho,
            lines,
        } => curves::scan_derived(ctx, n, (derived, x), (*u, rho), lines),
        _ => unreachable!("draw handles the other kinds"),
    }
}

/// Draw a diagram panel, which follows branches of its own: phases, gain, transitions.
fn draw_diagram(kind: &Panel, n: &PanelConfig, ctx: &Ctx) -> Result<(), Error> {
    match kind {
        Panel::Phases {
            single,
            tube,
            derived,
            levels,
            rho,
            along,
            values,
        } => {
            let along = along.zip(values.as_ref());
            phases::phases(
                ctx,
                n,
                (single, tube, derived),
                (levels, rho.as_ref()),
                along,
            )
        }
        Panel::Gain {
            tube,
            thickness,
            rho,
            levels,
        } => gain::gain(ctx, n, tube, (thickness, rho), levels),
        Panel::Transitions {
            sweep,
            rho,
            along,
            values,
            u,
            branches_rho,
            branches,
            contact_limit,
        } => diagram::diagrams(
            ctx,
            n,
            (sweep, *along),
            (rho, &values.values()),
            *u,
            (*branches_rho, branches),
            contact_limit.as_ref(),
        ),
        _ => unreachable!("draw_study hands on only the diagrams"),
    }
}

/// Run a study and draw its panels into `out`, with its README and summary.
pub fn figure(study: &Study, out: &Path, progress: bool) -> Result<StudyReport, Error> {
    let _lock = crate::study::lock::OutLock::acquire(out)?;
    let report = run_study_locked(study, out, progress)?;
    let ctx = Ctx {
        study,
        report: &report,
        out,
    };
    for p in &study.panels {
        draw(p, &ctx)?;
    }
    readme::write(&ctx)?;
    Ok(report)
}
