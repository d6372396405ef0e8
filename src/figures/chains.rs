//! Chain panels (beyond the paper): E_np/n against n next to (E_1p + (n − 1)E_tube)/n, the
//! increments E_np − E_(n−1)p − E_tube, and the spacings along each chain. Energies are
//! extrapolated in N where the sweeps have error estimates.

use super::panel::PanelConfig;
use super::{Ctx, Solved};
use crate::error::Error;
use crate::output::plot::{Plot, Series, Style};
use crate::output::{Csv, num};

/// One chain at one u: n, E_np (best) and its bar, and the state.
struct Link<'a> {
    n: usize,
    energy: f64,
    bar: Option<f64>,
    state: Solved<'a>,
}

/// The chains of `names` at (ρ, u), in order of n.
fn links<'a>(ctx: &'a Ctx, names: &[String], rho: Option<f64>, u: f64) -> Vec<Link<'a>> {
    let mut out: Vec<Link> = names
        .iter()
        .filter_map(|c| ctx.state(c, rho, u))
        .filter_map(|s| {
            let n = s.observed.chain.as_ref()?.particles;
            Some(Link {
                n,
                energy: s.best_energy(),
                bar: s.error_bar(),
                state: s,
            })
        })
        .collect();
    out.sort_by_key(|l| l.n);
    out
}

/// E_np/n (or, with `increments`, E_np − E_(n−1)p − E_tube) against n for each u; the table
/// of both.
pub fn energy(
    ctx: &Ctx,
    p: &PanelConfig,
    chains: &[String],
    (single, tube): (&String, &String),
    us: &[f64],
    rho: Option<f64>,
    increments: bool,
) -> Result<(), Error> {
    let head = [
        "n",
        "u",
        "points",
        "E",
        "E_error_bar",
        "E_per_particle",
        "E_estimate",
        "E_increment",
        "E_tube",
    ];
    let mut csv = Csv::new(&head);
    let mut series = Vec::new();
    for (k, &u) in us.iter().enumerate() {
        let (Some(s), Some(t)) = (ctx.state(single, rho, u), ctx.state(tube, rho, u)) else {
            continue;
        };
        let (e1, et) = (s.best_energy(), t.best_energy());
        let (mut per, mut est, mut inc) = (vec![(1.0, e1)], vec![(1.0, e1)], Vec::new());
        let mut prev = (1usize, e1);
        for l in links(ctx, chains, rho, u) {
            let nf = l.n as f64;
            let estimate = e1 + (nf - 1.0) * et;
            let step = (l.n == prev.0 + 1).then_some(l.energy - prev.1 - et);
            prev = (l.n, l.energy);
            csv.row(&[
                l.n.to_string(),
                u.to_string(),
                l.state.points.to_string(),
                num(Some(l.energy)),
                num(l.bar),
                num(Some(l.energy / nf)),
                num(Some(estimate)),
                num(step),
                num(Some(et)),
            ]);
            per.push((nf, l.energy / nf));
            est.push((nf, estimate / nf));
            inc.extend(step.map(|d| (nf, d)));
        }
        if increments {
            series.push(Series::computed(format!("u = {u}"), inc).with_color(k));
            continue;
        }
        // The estimate as a line under the computed states' markers (they agree to 1e-3);
        // the tube's energy (n → ∞) labelled once.
        series.push(
            Series::line(format!("(E_{{1p}} + (n − 1)E_{{tube}})/n, u = {u}"), est).with_color(k),
        );
        series.push(Series::new(Style::Markers, format!("E_{{np}}/n, u = {u}"), per).with_color(k));
        let top = chains.len() as f64 + 1.0;
        let label = if k == 0 { "E_{tube} (n → ∞)" } else { "" };
        series.push(Series::reference(label, vec![(1.0, et), (top, et)]));
    }
    ctx.csv(&p.name, &csv)?;
    let y = match increments {
        true => "E_{np} − E_{(n−1)p} − E_{tube} (κ)",
        false => "E/n (κ)",
    };
    let plot = Plot {
        x_label: p.x_label("n"),
        y_label: p.y_label(y),
        series,
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)
}

/// The spacings L_k against k along each chain, one curve per (u, n).
pub fn spacings(
    ctx: &Ctx,
    p: &PanelConfig,
    chains: &[String],
    us: &[f64],
    rho: Option<f64>,
) -> Result<(), Error> {
    let mut csv = Csv::new(&["n", "u", "k", "L_k", "dE_dL_k"]);
    let mut series = Vec::new();
    for &u in us {
        for l in links(ctx, chains, rho, u) {
            let Some(c) = &l.state.observed.chain else {
                continue;
            };
            let pts: Vec<(f64, f64)> = c
                .spacings
                .iter()
                .enumerate()
                .map(|(k, &x)| ((k + 1) as f64, x))
                .collect();
            for (k, (&x, f)) in c.spacings.iter().zip(&c.contact_forces).enumerate() {
                csv.row(&[
                    l.n.to_string(),
                    u.to_string(),
                    (k + 1).to_string(),
                    num(Some(x)),
                    num(*f),
                ]);
            }
            let color = series.len();
            series.push(Series::computed(format!("u = {u}, n = {}", l.n), pts).with_color(color));
        }
    }
    ctx.csv(&p.name, &csv)?;
    let plot = Plot {
        x_label: p.x_label("k"),
        y_label: p.y_label("L_k/R"),
        series,
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)
}
