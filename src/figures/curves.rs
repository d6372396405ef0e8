//! Panels of curves: the Morse potential, a quantity of a sweep against u (one curve per
//! ρ), and a derived quantity against u with its error bars.

use super::Ctx;
use crate::config::panel::{Line, PanelConfig, Quantity};
use crate::config::{Axis, Config};
use crate::error::Error;
use crate::output::plot::{Plot, Series, Style};
use crate::output::{Csv, num};
use crate::physics::morse;
use std::f64::consts::PI;

/// Points of the analytic potential.
const POTENTIAL_SAMPLES: usize = 600;
/// Its range of d/ρ: from where the repulsive wall reaches V = 1.2U (d = −0.91ρ) to where
/// the attraction has decayed to 1% of U.
const POTENTIAL_RANGE: (f64, f64) = (-0.91, 5.3);
/// Its V/U range: the wall's top to just below the minimum −1.
const POTENTIAL_V_RANGE: (f64, f64) = (-1.1, 1.25);

/// The label of a curve at ρ.
pub(crate) fn rho_label(rho: f64) -> String {
    format!("ρ = {rho}R")
}

/// The reference lines of a panel over x ∈ [x0, x1].
fn reference_lines(lines: &[Line], (x0, x1): (f64, f64)) -> Vec<Series> {
    lines
        .iter()
        .map(|l| match l {
            Line::Zero => Series::reference("", vec![(x0, 0.0), (x1, 0.0)]),
            Line::ContactLimit => {
                // ρ → 0: E_1p = 0 below u = 2 and 4π(2 − u) above (model.md).
                let knee = 2.0f64.clamp(x0, x1);
                let limit = |u: f64| if u < 2.0 { 0.0 } else { 4.0 * PI * (2.0 - u) };
                Series::reference(
                    "ρ → 0",
                    vec![(x0, limit(x0)), (knee, limit(knee)), (x1, limit(x1))],
                )
            }
            Line::BendingBound => {
                Series::reference("4πκ/R (bound)", vec![(x0, 4.0 * PI), (x1, 4.0 * PI)])
            }
        })
        .collect()
}

/// The x label of a scan whose sweeps no single key tells apart (a panel's `x_label` names
/// it better).
const UNNAMED_PARAMETER: &str = "parameter";

/// The config of sweep `name`.
fn config_of<'a>(ctx: &'a Ctx, name: &str) -> Option<&'a Config> {
    ctx.study.sweep(name).map(|s| &s.config)
}

/// The key a scan runs along: the one whose single value in every config of entry k is
/// x\[k\], for every k, with the x values not all equal (None if no key is).
fn scanned_axis(configs: &[Vec<&Config>], xs: &[f64]) -> Option<Axis> {
    let varies = xs.windows(2).any(|w| w[0] != w[1]);
    let holds = |a: Axis, cfg: &Config, x: f64| a.values(cfg).is_some_and(|v| v == [x]);
    Axis::ALL.into_iter().filter(|_| varies).find(|&a| {
        configs
            .iter()
            .zip(xs)
            .all(|(cs, &x)| !cs.is_empty() && cs.iter().all(|c| holds(a, c, x)))
    })
}

/// The x of a scan: its axis label, its column in the panel's table and its values, in
/// physical units where the study has `[units]` and the key a dimension.
struct ScanX {
    label: String,
    column: String,
    values: Vec<f64>,
}

fn scan_x(ctx: &Ctx, axis: Option<Axis>, xs: &[f64]) -> ScanX {
    let model = ScanX {
        label: axis.map_or(UNNAMED_PARAMETER, Axis::label).into(),
        column: axis.map_or("x", Axis::column).into(),
        values: xs.to_vec(),
    };
    let (Some(a), Some(units)) = (axis, ctx.study.units.as_ref()) else {
        return model;
    };
    let physical: Option<Vec<_>> = xs.iter().map(|&x| a.physical(units, x)).collect();
    match physical.as_deref() {
        Some([(label, unit, _), ..]) => ScanX {
            label: label.to_string(),
            column: format!("{}_{unit}", a.column()),
            values: physical.iter().flatten().map(|p| p.2).collect(),
        },
        _ => model,
    }
}

/// The y label of several derived quantities drawn together: the first one's.
fn derived_label<'a>(ctx: &'a Ctx, names: &[String]) -> &'a str {
    let first = names
        .first()
        .and_then(|n| ctx.study.derived.iter().find(|d| d.name == *n));
    first.map_or("", |d| d.label())
}

/// The x range of series.
fn x_span(series: &[Series]) -> (f64, f64) {
    let xs = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// The Morse potential V(d)/U against d/ρ.
pub fn potential(ctx: &Ctx, p: &PanelConfig) -> Result<(), Error> {
    let (a, b) = POTENTIAL_RANGE;
    let pts: Vec<(f64, f64)> = (0..=POTENTIAL_SAMPLES)
        .map(|i| a + (b - a) * i as f64 / POTENTIAL_SAMPLES as f64)
        .map(|x| (x, morse(x, 1.0, 1.0)))
        .collect();
    let mut csv = Csv::new(&["d_over_rho", "V_over_U"]);
    for &(x, v) in &pts {
        csv.row(&[num(Some(x)), num(Some(v))]);
    }
    ctx.csv(&p.name, &csv)?;
    let mut series = vec![Series::line("", pts)];
    series.extend(reference_lines(&[Line::Zero], (a, b)));
    let plot = Plot {
        x_label: p.x_label("d/ρ"),
        y_label: p.y_label("V(d)/U"),
        series,
        y_range: Some(POTENTIAL_V_RANGE),
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)
}

/// One curve of `pts` (x, value, bar): rows of `csv` led by `key`, and a series with error
/// bars in colour k.
fn curve(
    csv: &mut Csv,
    k: usize,
    (key, label): (&[String], &str),
    pts: &[(f64, f64, Option<f64>)],
) -> Series {
    for &(x, v, e) in pts {
        let cells = [x.to_string(), num(Some(v)), num(e)];
        csv.row(&[key, cells.as_slice()].concat());
    }
    let errors = pts.iter().map(|p| p.2.unwrap_or(0.0)).collect();
    let xy = pts.iter().map(|p| (p.0, p.1)).collect();
    Series::computed(label, xy)
        .with_errors(errors)
        .with_color(k)
}

/// A point of a curve: x, the value, its error bar.
type Point = (f64, f64, Option<f64>);

/// One ρ's curve: rows led by ρ, labelled by it.
fn rho_curve(csv: &mut Csv, k: usize, rho: f64, pts: &[(f64, f64, Option<f64>)]) -> Series {
    curve(csv, k, (&[rho.to_string()], &rho_label(rho)), pts)
}

/// A curve of states that breaks where the equilibrium jumps between neighbouring points
/// ([`crate::study::StateRecord::jumps_to`]): one series per stretch of one branch (the
/// first labelled), and a dashed segment in the curve's colour across each jump.
fn broken_curve(
    csv: &mut Csv,
    k: usize,
    key_label: (&[String], &str),
    states: &[(&crate::study::StateRecord, Point)],
) -> Vec<Series> {
    let pts: Vec<Point> = states.iter().map(|s| s.1).collect();
    let mut out = vec![curve(csv, k, key_label, &pts)];
    let cuts: Vec<usize> = (1..states.len())
        .filter(|&i| states[i - 1].0.jumps_to(states[i].0))
        .collect();
    if cuts.is_empty() {
        return out;
    }
    out.clear();
    let bounds: Vec<usize> = std::iter::once(0)
        .chain(cuts.iter().copied())
        .chain(std::iter::once(pts.len()))
        .collect();
    for (n, w) in bounds.windows(2).enumerate() {
        let label = if n == 0 { key_label.1 } else { "" };
        let seg = &pts[w[0]..w[1]];
        let errors = seg.iter().map(|p| p.2.unwrap_or(0.0)).collect();
        let xy = seg.iter().map(|p| (p.0, p.1)).collect();
        out.push(
            Series::computed(label, xy)
                .with_errors(errors)
                .with_color(k),
        );
    }
    for &i in &cuts {
        let across = vec![(pts[i - 1].0, pts[i - 1].1), (pts[i].0, pts[i].1)];
        out.push(Series::new(Style::Dashed, "", across).with_color(k));
    }
    out
}

/// Write a panel of curves: its data, then the plot with its reference lines (axis labels
/// the panel's, else `x` and `y`).
fn write_curves(
    ctx: &Ctx,
    p: &PanelConfig,
    csv: &Csv,
    mut series: Vec<Series>,
    lines: &[Line],
    (x, y): (&str, &str),
) -> Result<(), Error> {
    ctx.csv(&p.name, csv)?;
    let span = x_span(&series);
    series.extend(reference_lines(lines, span));
    let plot = Plot {
        x_label: p.x_label(x),
        y_label: p.y_label(y),
        series,
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)
}

/// The label of a curve at the values `at` of the keys besides x (`ρ = 0.1R, σ̃ = 0.5`).
fn at_label(at: &[(Axis, f64)]) -> String {
    let part = |&(a, v): &(Axis, f64)| match a {
        Axis::Rho => rho_label(v),
        a => format!("{} = {}", a.symbol(), crate::output::signed(v)),
    };
    at.iter().map(part).collect::<Vec<_>>().join(", ")
}

/// A curve's items with their values of the keys besides x.
type Group<T> = (Vec<(Axis, f64)>, Vec<T>);

/// Items grouped by their values of `others` (in the order the groups first appear), each
/// group with those values.
fn groups<T>(
    items: impl IntoIterator<Item = T>,
    others: &[Axis],
    at: impl Fn(&T, Axis) -> Option<f64>,
) -> Vec<Group<T>> {
    let mut out: Vec<Group<T>> = Vec::new();
    for item in items {
        let key: Vec<(Axis, f64)> = others
            .iter()
            .map(|&a| (a, at(&item, a).unwrap_or(f64::NAN)))
            .collect();
        let same = |g: &&mut Group<T>| {
            g.0.iter()
                .zip(&key)
                .all(|(p, q)| p.1.to_bits() == q.1.to_bits())
        };
        match out.iter_mut().find(same) {
            Some(g) => g.1.push(item),
            None => out.push((key, vec![item])),
        }
    }
    out
}

/// The cells of a curve's key columns.
fn key_cells(at: &[(Axis, f64)]) -> Vec<String> {
    at.iter().map(|p| p.1.to_string()).collect()
}

/// The header of a panel of curves against x: the other keys, x, the value and its bar.
fn curves_head<'a>(others: &'a [Axis], x: Axis, y: &'a str, bar: &'a str) -> Vec<&'a str> {
    let mut head: Vec<&str> = others.iter().map(|a| a.column()).collect();
    head.extend([x.column(), y, bar]);
    head
}

/// A quantity of a sweep against one of its keys x, one curve per value of the other keys
/// it varies (ρ: those listed, or all), with error bars where estimated.
pub fn curves(
    ctx: &Ctx,
    p: &PanelConfig,
    (sweep, x, y): (&str, Axis, Quantity),
    rho: &Option<Vec<f64>>,
    lines: &[Line],
) -> Result<(), Error> {
    let Some(cfg) = ctx.study.sweep(sweep).map(|s| &s.config) else {
        return Ok(());
    };
    let others: Vec<Axis> = cfg.told_apart().into_iter().filter(|&a| a != x).collect();
    let bar = format!("{}_error_bar", y.column());
    let mut csv = Csv::new(&curves_head(&others, x, y.column(), &bar));
    let rhos = ctx.rhos(sweep, rho);
    let states = ctx.states(sweep, None);
    let listed = states.iter().filter(|s| rhos.contains(&s.rho));
    let mut series = Vec::new();
    for (k, (at, group)) in groups(listed, &others, |s, a| s.at(a))
        .into_iter()
        .enumerate()
    {
        let mut pts: Vec<_> = group
            .iter()
            .filter_map(|s| Some((s.rec, (s.at(x)?, s.quantity(y)?, s.quantity_error(y)))))
            .collect();
        pts.sort_by(|a, b| a.1.0.total_cmp(&b.1.0));
        let label = at_label(&at);
        series.extend(broken_curve(&mut csv, k, (&key_cells(&at), &label), &pts));
    }
    let label = y.label(cfg.scene.kind);
    write_curves(ctx, p, &csv, series, lines, (x.label(), &label))
}

/// A derived quantity against one of its keys x, one curve per value of the other keys
/// (ρ: those listed, or all), with its error bars.
pub fn derived(
    ctx: &Ctx,
    p: &PanelConfig,
    (name, x): (&str, Axis),
    rho: &Option<Vec<f64>>,
    lines: &[Line],
) -> Result<(), Error> {
    let Some(d) = ctx.study.derived.iter().find(|d| d.name == name) else {
        return Ok(());
    };
    let others: Vec<Axis> = d.axes().iter().copied().filter(|&a| a != x).collect();
    let rows = ctx.report.derived(name);
    let listed = rows
        .iter()
        .filter(|r| rho.as_ref().is_none_or(|l| l.contains(&r.rho)));
    let bar = format!("{name}_error_bar");
    let mut csv = Csv::new(&curves_head(&others, x, name, &bar));
    let mut series = Vec::new();
    for (k, (at, group)) in groups(listed, &others, |r, a| r.of(a))
        .into_iter()
        .enumerate()
    {
        let mut pts: Vec<(f64, f64, Option<f64>)> = group
            .iter()
            .filter_map(|r| Some((r.of(x)?, r.value?, r.error_bar)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(curve(&mut csv, k, (&key_cells(&at), &at_label(&at)), &pts));
    }
    write_curves(ctx, p, &csv, series, lines, (x.label(), d.label()))
}

/// A quantity of several sweeps against u at one ρ, a curve per sweep.
pub fn compare(
    ctx: &Ctx,
    p: &PanelConfig,
    (sweeps, labels): (&[String], &[String]),
    y: Quantity,
    rho: f64,
    lines: &[Line],
) -> Result<(), Error> {
    let bar = format!("{}_error_bar", y.column());
    let mut csv = Csv::new(&["curve", "u", y.column(), &bar]);
    let mut series = Vec::new();
    for (k, (sweep, label)) in sweeps.iter().zip(labels).enumerate() {
        let states = ctx.states(sweep, Some(rho));
        let pts: Vec<_> = states
            .iter()
            .filter_map(|s| Some((s.rec, (s.u, s.quantity(y)?, s.quantity_error(y)))))
            .collect();
        series.extend(broken_curve(
            &mut csv,
            k,
            (std::slice::from_ref(label), label),
            &pts,
        ));
    }
    let scene = sweeps.first().and_then(|s| ctx.study.sweep(s));
    let label = scene.map_or(String::new(), |s| y.label(s.config.scene.kind));
    write_curves(ctx, p, &csv, series, lines, ("u", &label))
}

/// Several derived quantities against u at one ρ, a curve per quantity.
pub fn compare_derived(
    ctx: &Ctx,
    p: &PanelConfig,
    (derived, labels): (&[String], &[String]),
    rho: f64,
    lines: &[Line],
) -> Result<(), Error> {
    let mut csv = Csv::new(&["curve", "u", "value", "error_bar"]);
    let mut series = Vec::new();
    for (k, (name, label)) in derived.iter().zip(labels).enumerate() {
        let pts: Vec<(f64, f64, Option<f64>)> = ctx
            .report
            .derived(name)
            .iter()
            .filter(|r| r.rho == rho)
            .filter_map(|r| Some((r.u, r.value?, r.error_bar)))
            .collect();
        series.push(curve(
            &mut csv,
            k,
            (std::slice::from_ref(label), label),
            &pts,
        ));
    }
    write_curves(
        ctx,
        p,
        &csv,
        series,
        lines,
        ("u", derived_label(ctx, derived)),
    )
}

/// A quantity of several sweeps at one u against the parameter x that tells them apart, a
/// curve per ρ.
pub fn scan(
    ctx: &Ctx,
    p: &PanelConfig,
    (sweeps, xs): (&[String], &[f64]),
    y: Quantity,
    (u, rhos): (f64, &[f64]),
    lines: &[Line],
) -> Result<(), Error> {
    let configs: Vec<Vec<&Config>> = sweeps
        .iter()
        .map(|s| config_of(ctx, s).into_iter().collect())
        .collect();
    let x = scan_x(ctx, scanned_axis(&configs, xs), xs);
    let bar = format!("{}_error_bar", y.column());
    let mut csv = Csv::new(&["rho", &x.column, y.column(), &bar]);
    let mut series = Vec::new();
    for (k, &rho) in rhos.iter().enumerate() {
        let pts: Vec<(f64, f64, Option<f64>)> = sweeps
            .iter()
            .zip(&x.values)
            .filter_map(|(s, &x)| {
                let states = ctx.states(s, Some(rho));
                let st = states.iter().find(|st| st.u == u)?;
                Some((x, st.quantity(y)?, st.quantity_error(y)))
            })
            .collect();
        series.push(rho_curve(&mut csv, k, rho, &pts));
    }
    let scene = sweeps.first().and_then(|s| ctx.study.sweep(s));
    let label = scene.map_or(String::new(), |s| y.label(s.config.scene.kind));
    write_curves(ctx, p, &csv, series, lines, (&x.label, &label))
}

/// Several derived quantities at one u against the parameter x that tells them apart, a
/// curve per ρ.
pub fn scan_derived(
    ctx: &Ctx,
    p: &PanelConfig,
    (derived, xs): (&[String], &[f64]),
    (u, rhos): (f64, &[f64]),
    lines: &[Line],
) -> Result<(), Error> {
    let configs: Vec<Vec<&Config>> = derived
        .iter()
        .map(|d| ctx.study.derived.iter().find(|q| q.name == *d))
        .map(|d| {
            d.map_or(Vec::new(), |d| {
                d.terms
                    .iter()
                    .filter_map(|t| config_of(ctx, &t.sweep))
                    .collect()
            })
        })
        .collect();
    let x = scan_x(ctx, scanned_axis(&configs, xs), xs);
    let mut csv = Csv::new(&["rho", &x.column, "value", "error_bar"]);
    let mut series = Vec::new();
    for (k, &rho) in rhos.iter().enumerate() {
        let pts: Vec<(f64, f64, Option<f64>)> = derived
            .iter()
            .zip(&x.values)
            .filter_map(|(d, &x)| {
                let rows = ctx.report.derived(d);
                let r = rows.iter().find(|r| r.rho == rho && r.u == u)?;
                Some((x, r.value?, r.error_bar))
            })
            .collect();
        series.push(rho_curve(&mut csv, k, rho, &pts));
    }
    let y = derived_label(ctx, derived);
    write_curves(ctx, p, &csv, series, lines, (&x.label, y))
}
