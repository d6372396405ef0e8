//! The files a study writes: results.csv (one row per state), profiles.csv, densities.csv,
//! and summary.json (how the study was run, next to its numbers).

use super::estimate::ErrorEstimate;
use super::identity::Identity;
use super::record::{Active, LastIterate, RecordStatus, StateRecord};
use super::shard::Shard;
use crate::config::{Config, GridKind};
use crate::error::Error;
use crate::output::{Csv, num, write_atomic};
use crate::scene::chain::ChainRecord;
use crate::scene::tube::Branch;
use serde::Serialize;
use std::path::Path;

/// How a study was run, next to its numbers.
#[derive(Serialize)]
struct Summary<'a> {
    tubewrap_version: &'static str,
    scene: String,
    config: &'a Config,
    /// Everything besides (ρ, u) that determined the states, and its fingerprint.
    identity: &'a Identity,
    fingerprint: String,
    points: usize,
    grid: GridKind,
    tolerance: f64,
    /// Set when this is one shard of a sweep (`tubewrap merge` joins them).
    #[serde(skip_serializing_if = "Option::is_none")]
    shard: Option<Shard>,
    states: usize,
    converged: usize,
    wall_time_s: f64,
    per_state: Vec<StateSummary<'a>>,
}

#[derive(Serialize)]
struct StateSummary<'a> {
    rho: f64,
    u: f64,
    status: RecordStatus,
    message: &'a str,
    energy: Option<f64>,
    error: Option<&'a ErrorEstimate>,
    #[serde(skip_serializing_if = "Option::is_none")]
    charts: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spacing: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    contact_force: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    branch: Option<Branch>,
    #[serde(skip_serializing_if = "Option::is_none")]
    chain: Option<&'a ChainRecord>,
    iterations: usize,
    time_s: f64,
    kkt: Option<f64>,
    active: &'a [Active],
    wrapping_limits: &'a [String],
    path: &'a [String],
    /// Where the solver stopped, for a state that is not a solution.
    #[serde(skip_serializing_if = "Option::is_none")]
    last_iterate: Option<&'a LastIterate>,
}

impl<'a> StateSummary<'a> {
    fn of(r: &'a StateRecord) -> Self {
        let o = r.values.as_ref().map(|v| &v.observed);
        Self {
            rho: r.rho,
            u: r.u,
            status: r.status,
            message: &r.message,
            energy: r.energy(),
            error: r.error.as_ref(),
            charts: o.map(|o| o.charts.as_str()),
            spacing: o.and_then(|o| o.spacing),
            contact_force: o.and_then(|o| o.contact_force),
            branch: o.and_then(|o| o.branch),
            chain: o.and_then(|o| o.chain.as_ref()),
            iterations: r.iterations,
            time_s: r.time_s,
            kkt: r.kkt,
            active: &r.active,
            wrapping_limits: &r.wrapping_limits,
            path: &r.path,
            last_iterate: r.last_iterate.as_ref(),
        }
    }
}

/// The columns of results.csv.
const RESULT_COLUMNS: [&str; 24] = [
    "rho",
    "u",
    "points",
    "status",
    "energy",
    "bending",
    "adhesion",
    "wrapped_fraction",
    "contact_angle_deg",
    "neck_radius",
    "charts",
    "energy_extrapolated",
    "energy_error_bar",
    "iterations",
    "time_s",
    "wrapping_limits",
    "spacing",
    "dE_dL_at_held_L",
    "branch",
    "particles",
    "energy_per_particle",
    "spacings",
    "dE_dL_k",
    "wrapped_fractions",
];

/// Values separated by spaces (one CSV cell); a missing value is written as `-`.
fn join(v: impl Iterator<Item = Option<f64>>) -> String {
    v.map(|x| x.map_or("-".to_string(), |x| num(Some(x))))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The chain columns of a row (empty for other scenes).
fn chain_cells(c: Option<&ChainRecord>) -> [String; 5] {
    let Some(c) = c else {
        return Default::default();
    };
    [
        c.particles.to_string(),
        num(Some(c.energy_per_particle)),
        join(c.spacings.iter().map(|&l| Some(l))),
        join(c.contact_forces.iter().copied()),
        join(c.wrapped_fractions.iter().map(|&w| Some(w))),
    ]
}

/// The columns that hold a solution's numbers (empty for a state that is not one).
fn value_cells(r: &StateRecord) -> [String; 7] {
    let Some(v) = &r.values else {
        return Default::default();
    };
    let o = &v.observed;
    [
        num(Some(v.energy)),
        num(Some(o.bending)),
        num(Some(o.adhesion)),
        num(Some(o.wrapped_fraction)),
        num(o.contact_angle),
        num(o.neck_radius),
        o.charts.clone(),
    ]
}

fn result_row(r: &StateRecord) -> Vec<String> {
    let o = r.values.as_ref().map(|v| &v.observed);
    let mut row = vec![
        r.rho.to_string(),
        r.u.to_string(),
        r.points.to_string(),
        r.status.to_string(),
    ];
    row.extend(value_cells(r));
    row.extend([
        num(r.error.as_ref().map(|e| e.extrapolated)),
        num(r.error.as_ref().map(|e| e.error_bar)),
        r.iterations.to_string(),
        format!("{:.4}", r.time_s),
        r.wrapping_limits.join(" "),
        num(o.and_then(|o| o.spacing)),
        num(o.and_then(|o| o.contact_force)),
        o.and_then(|o| o.branch)
            .map_or("", Branch::name)
            .to_string(),
    ]);
    row.extend(chain_cells(o.and_then(|o| o.chain.as_ref())));
    row
}

/// results.csv, profiles.csv and densities.csv of `records`.
fn tables(records: &[StateRecord]) -> [(Csv, &'static str); 3] {
    let mut t = Csv::new(&RESULT_COLUMNS);
    let mut prof = Csv::new(&["rho", "u", "r", "z"]);
    let mut dens = Csv::new(&["rho", "u", "z", "e_be", "e_ad", "e"]);
    for r in records {
        t.row(&result_row(r));
        let (rho, u) = (r.rho.to_string(), r.u.to_string());
        let Some(v) = &r.values else {
            continue;
        };
        for &(x, z) in &v.observed.profile {
            prof.row(&[rho.clone(), u.clone(), num(Some(x)), num(Some(z))]);
        }
        for d in &v.observed.densities {
            let v = [d.z, d.e_be, d.e_ad, d.e].map(|v| num(Some(v)));
            dens.row(&[[rho.clone(), u.clone()].as_slice(), &v].concat());
        }
    }
    [
        (t, "results.csv"),
        (prof, "profiles.csv"),
        (dens, "densities.csv"),
    ]
}

/// results.csv, profiles.csv, densities.csv and summary.json.
pub fn write_results(
    cfg: &Config,
    identity: &Identity,
    out: &Path,
    records: &[StateRecord],
    wall: f64,
    shard: Option<Shard>,
) -> Result<(), Error> {
    for (csv, name) in tables(records) {
        let p = out.join(name);
        csv.write(&p)
            .map_err(|e| Error::io(format!("cannot write {}", p.display()), e))?;
    }
    let summary = Summary {
        tubewrap_version: env!("CARGO_PKG_VERSION"),
        scene: cfg.scene.kind.to_string(),
        config: cfg,
        identity,
        fingerprint: identity.fingerprint(),
        points: cfg.grid.points,
        grid: cfg.grid.kind,
        tolerance: cfg.solver.tol,
        shard,
        states: records.len(),
        converged: records.iter().filter(|r| r.converged()).count(),
        wall_time_s: wall,
        per_state: records.iter().map(StateSummary::of).collect(),
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::io("cannot serialise the summary", std::io::Error::other(e)))?;
    let p = out.join("summary.json");
    write_atomic(&p, json.as_bytes())
        .map_err(|e| Error::io(format!("cannot write {}", p.display()), e))
}
