//! The free optimum against u: the spacing L* of the tube and the hard core's multiplier
//! dE/dL (0 where L is free), per ρ, with the u where L leaves 2R.

use super::{distinct, plot};
use crate::error::Error;
use crate::figures::panel::PanelConfig;
use crate::figures::{Ctx, Solved, curves::rho_label};
use crate::output::plot::{Series, Style};
use crate::output::{Csv, num};
use crate::study::{Phase, StateRecord};

/// Where L leaves the hard core between two neighbouring states of a sweep: the u, and how
/// it was found.
struct Leave {
    below: f64,
    above: f64,
    u: f64,
    how: &'static str,
}

/// Where L leaves 2R in `row` (open states sorted by u): at a jump halfway between the
/// states; where it lifts off smoothly, where the multiplier's line through the last two
/// states at contact reaches zero (within the bracket).
fn leave(row: &[(&StateRecord, Solved)]) -> Option<Leave> {
    let held = |s: &Solved| s.observed.contact_force;
    let i = (1..row.len()).find(|&i| held(&row[i - 1].1).is_some() && held(&row[i].1).is_none())?;
    let (below, above) = (row[i - 1].0.u, row[i].0.u);
    if row[i - 1].0.jumps_to(row[i].0) || i < 2 || held(&row[i - 2].1).is_none() {
        let how = if row[i - 1].0.jumps_to(row[i].0) {
            "jump"
        } else {
            "bracket"
        };
        return Some(Leave {
            below,
            above,
            u: 0.5 * (below + above),
            how,
        });
    }
    let (u1, m1) = (row[i - 2].0.u, held(&row[i - 2].1)?);
    let m2 = held(&row[i - 1].1)?;
    let u = (below - m2 * (below - u1) / (m2 - m1)).clamp(below, above);
    Some(Leave {
        below,
        above,
        u,
        how: "multiplier extrapolated to zero",
    })
}

/// L* and the hard core's multiplier against u for each ρ of the free sweep `sweep` (those
/// listed), with where L leaves 2R: `<name>_L` and `<name>_dE_dL`.
pub fn bound(ctx: &Ctx, p: &PanelConfig, sweep: &str, rho: &Option<Vec<f64>>) -> Result<(), Error> {
    let mut csv = Csv::new(&["rho", "u", "phase", "branch", "L", "dE_dL", "bound_active"]);
    let mut leaves = Csv::new(&["rho", "u_at_contact", "u_free", "u_leave", "how"]);
    let (mut ls, mut fs) = (Vec::new(), Vec::new());
    for (k, rho) in ctx.rhos(sweep, rho).into_iter().enumerate() {
        let recs: Vec<&StateRecord> = ctx
            .report
            .records(sweep)
            .iter()
            .filter(|r| r.rho == rho)
            .collect();
        let mut row: Vec<(&StateRecord, Solved)> = distinct(&recs, |r| Some(r.u))
            .into_iter()
            .filter_map(|u| recs.iter().find(|r| r.u == u))
            .filter(|r| r.phase != Some(Phase::Enveloped))
            .filter_map(|&r| Some((r, Solved::of(r)?)))
            .collect();
        row.sort_by(|a, b| a.0.u.total_cmp(&b.0.u));
        for (r, s) in &row {
            let f = s.observed.contact_force;
            csv.row(&[
                rho.to_string(),
                r.u.to_string(),
                r.phase.map(|p| p.to_string()).unwrap_or_default(),
                r.branch.map(|b| b.to_string()).unwrap_or_default(),
                num(s.observed.spacing),
                num(Some(f.unwrap_or(0.0))),
                f.is_some().to_string(),
            ]);
        }
        let pts = |f: &dyn Fn(&Solved) -> Option<f64>| {
            row.iter()
                .filter_map(|(r, s)| Some((r.u, f(s)?)))
                .collect::<Vec<_>>()
        };
        ls.push(Series::computed(rho_label(rho), pts(&|s| s.observed.spacing)).with_color(k));
        fs.push(
            Series::computed(
                rho_label(rho),
                pts(&|s| Some(s.observed.contact_force.unwrap_or(0.0))),
            )
            .with_color(k),
        );
        if let Some(v) = leave(&row) {
            leaves.row(&[
                rho.to_string(),
                v.below.to_string(),
                v.above.to_string(),
                num(Some(v.u)),
                v.how.into(),
            ]);
            let label = format!("leaves 2R at u ≈ {:.3}", v.u);
            let mark = |s: &[Series]| {
                span(s).map(|(a, b)| {
                    Series::new(Style::Dashed, label.clone(), vec![(v.u, a), (v.u, b)])
                        .with_color(k)
                })
            };
            let (ml, mf) = (mark(&ls), mark(&fs));
            ls.extend(ml);
            fs.extend(mf);
        }
    }
    ctx.csv(&p.name, &csv)?;
    ctx.csv(&format!("{}_leave", p.name), &leaves)?;
    let u = "u = UR^{2}/κ";
    ctx.plot(
        &format!("{}_L", p.name),
        &plot(p, u, "spacing L*/R (free, L ≥ 2R)", ls, None),
    )?;
    let y = "hard-core multiplier dE/dL (κ/R)";
    ctx.plot(&format!("{}_dE_dL", p.name), &plot(p, u, y, fs, None))
}

/// The y span of the points of `series`.
fn span(series: &[Series]) -> Option<(f64, f64)> {
    let ys = series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
    ys.fold(None, |a: Option<(f64, f64)>, y| {
        Some(a.map_or((y, y), |(lo, hi)| (lo.min(y), hi.max(y))))
    })
}
