//! Constraint-active against inactive optima: a table of tube optima under different
//! spacing conditions with their active constraints and multipliers (dE/dL for spacings),
//! and the membrane-mediated interaction E_tube(L) with L pinned, continued in L.

use super::panel::PanelConfig;
use super::{Ctx, Solved};
use crate::config::Values;
use crate::error::Error;
use crate::output::plot::{Plot, Series};
use crate::output::{Csv, num};
use crate::scene::spacing::Spacing;
use crate::scene::tube::{Tube, TubeSpec, TubeState};
use crate::scene::{Scene, cold, from_neighbour};
use crate::sqp::Settings;
use rayon::prelude::*;

/// The tube optima of every sweep at every (ρ, u) of the first, one row per sweep.
pub fn table(ctx: &Ctx, p: &PanelConfig, sweeps: &[String]) -> Result<(), Error> {
    let head = [
        "rho", "u", "sweep", "spacing", "status", "E", "L", "dE_dL", "active",
    ];
    let mut csv = Csv::new(&head);
    let first = sweeps.first().map_or(&[][..], |s| ctx.report.records(s));
    for r0 in first {
        for s in sweeps {
            let Some(r) = ctx
                .report
                .records(s)
                .iter()
                .find(|r| r.rho == r0.rho && r.u == r0.u)
            else {
                continue;
            };
            let v = Solved::of(r);
            let condition = ctx
                .study
                .sweep(s)
                .map(|w| Spacing::of(&w.config).condition(w.config.model.particle()));
            let active: Vec<String> = r
                .active
                .iter()
                .map(|a| format!("{} ({:.4})", a.name, a.multiplier))
                .collect();
            csv.row(&[
                r.rho.to_string(),
                r.u.to_string(),
                s.clone(),
                condition.unwrap_or_default(),
                r.status.to_string(),
                num(v.map(|v| v.energy)),
                num(v.and_then(|v| v.observed.spacing)),
                num(v.and_then(|v| v.observed.contact_force)),
                active.join(" "),
            ]);
        }
    }
    ctx.csv(&p.name, &csv)
}

/// E_tube(L) at one u with L pinned at each value, continued in L from the first (cold).
fn scan(
    rho: f64,
    u: f64,
    ls: &[f64],
    points: usize,
    s: &Settings,
) -> Result<Vec<(f64, TubeState)>, Error> {
    let mut out: Vec<(f64, TubeState)> = Vec::new();
    for &l in ls {
        let mut spec = TubeSpec::new(rho, u, points);
        spec.options.spacing = Spacing::Pinned(l);
        let prev = out.last().map(|(_, st)| st);
        let st = match prev {
            Some(p) => from_neighbour(&spec, s, p),
            None => cold::<Tube>(&spec, s),
        }
        .map_err(|e| Error::Unavailable(e.to_string()))?;
        if st.is_physical() {
            out.push((l, st));
        }
    }
    Ok(out)
}

/// E_tube(L) continued upwards and downwards in L, the lower state at each L: continued one
/// way only, the scan stays on the branch it started on past where the other is lower
/// (model.md, "Two tube branches"; at ρ = 0.01, u = 3 the shallow one up to L = 2.25R).
fn scan_both_ways(
    rho: f64,
    u: f64,
    ls: &[f64],
    points: usize,
    s: &Settings,
) -> Result<Vec<(f64, TubeState)>, Error> {
    let reversed: Vec<f64> = ls.iter().rev().copied().collect();
    // (The scans share nothing: each on its own thread where one is free.)
    let (up, down) = rayon::join(
        || scan(rho, u, ls, points, s),
        || scan(rho, u, &reversed, points, s),
    );
    let (up, mut down) = (up?, down?);
    let mut out = Vec::new();
    for (l, a) in up {
        let other = down
            .iter()
            .position(|(m, _)| *m == l)
            .map(|k| down.swap_remove(k).1);
        let better = match other {
            Some(b) if b.solution.objective < a.solution.objective => b,
            _ => a,
        };
        out.push((l, better));
    }
    // States only the downward scan reached.
    out.extend(down);
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

/// The interaction E_tube(L): the pinned spacing's energy and dE/dL, one curve per ρ.
pub fn interaction(
    ctx: &Ctx,
    p: &PanelConfig,
    rhos: &[f64],
    u: f64,
    spacing: &Values,
    points: usize,
) -> Result<(), Error> {
    let settings = Settings::default();
    let mut csv = Csv::new(&["rho", "u", "L", "E", "dE_dL"]);
    let mut series = Vec::new();
    let ls = spacing.values();
    let scans: Result<Vec<_>, Error> = rhos
        .par_iter()
        .map(|&rho| scan_both_ways(rho, u, &ls, points, &settings))
        .collect();
    for (k, (&rho, scan)) in rhos.iter().zip(scans?).enumerate() {
        let mut pts = Vec::new();
        for (l, st) in scan {
            let e = st.solution.objective;
            let f = Tube::observe(&st).contact_force;
            csv.row(&[
                rho.to_string(),
                u.to_string(),
                num(Some(l)),
                num(Some(e)),
                num(f),
            ]);
            pts.push((l, e));
        }
        series.push(Series::computed(super::curves::rho_label(rho), pts).with_color(k));
    }
    ctx.csv(&p.name, &csv)?;
    let plot = Plot {
        x_label: p.x_label("L/R (pinned)"),
        y_label: p.y_label("E_{tube}/κ per particle"),
        series,
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)
}
