//! The wrapping phase diagram over (log₁₀ ρ, u): every state of a single-particle sweep
//! shaded by its class (weakly wrapped, deeply wrapped with an open neck, tight neck,
//! enveloped), with the lines where wrapping changes character bracketed to 1e-3 by
//! `transitions` (the sweep's grid only shades the regions); and beside it the map of
//! ΔE = E_tube − E_1p in bands, where the tube beats single wrapping.

use super::Ctx;
use super::panel::PanelConfig;
use crate::error::Error;
use crate::output::plot::{PALETTE, Plot, Region, Series, Style, tint};
use crate::output::{Csv, num};
use crate::scene::transitions::{Bracket, Transitions};
use crate::study::{Phase, StateRecord};
use plotters::style::RGBColor;

/// The wrapped fraction that separates weak from deep wrapping (the x = 1/2).
const HALF: f64 = 0.5;
/// How strongly a class's colour tints its region (light: the lines stay legible).
const CLASS_TINT: f64 = 0.35;
/// The bands of ΔE are shades of vermillion, so that the blue lines over them stand out.
const BAND_COLOR: usize = 1;

/// What a physical single-particle state is, for the diagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Class {
    Weak,
    Open,
    Tight,
    Enveloped,
}

impl Class {
    const ALL: [Class; 4] = [Class::Weak, Class::Open, Class::Tight, Class::Enveloped];

    fn of(r: &StateRecord) -> Option<Class> {
        let x = r.values.as_ref()?.observed.wrapped_fraction;
        Some(match r.phase? {
            Phase::Enveloped => Class::Enveloped,
            Phase::TightNeck => Class::Tight,
            Phase::Open if x < HALF => Class::Weak,
            Phase::Open => Class::Open,
        })
    }

    fn label(self) -> &'static str {
        match self {
            Class::Weak => "weakly wrapped (x < 1/2)",
            Class::Open => "deeply wrapped, open neck",
            Class::Tight => "tight neck",
            Class::Enveloped => "enveloped",
        }
    }

    fn fill(self) -> RGBColor {
        match self {
            Class::Weak => RGBColor(225, 225, 225),
            Class::Open => tint(PALETTE[5], CLASS_TINT),
            Class::Tight => tint(PALETTE[2], CLASS_TINT),
            Class::Enveloped => tint(PALETTE[4], CLASS_TINT),
        }
    }
}

/// One state of the (ρ, u) grid: its class and ΔE there.
struct GridState {
    rho: f64,
    u: f64,
    class: Option<Class>,
    wrapped_fraction: Option<f64>,
    energy: Option<f64>,
    delta_e: Option<f64>,
}

/// The single sweep's states with ΔE from the derived table, in (ρ, u) order.
fn grid(ctx: &Ctx, single: &str, derived: &str) -> Vec<GridState> {
    let delta = ctx.report.derived(derived);
    let mut v: Vec<GridState> = ctx
        .report
        .records(single)
        .iter()
        .map(|r| GridState {
            rho: r.rho,
            u: r.u,
            class: Class::of(r),
            wrapped_fraction: r.values.as_ref().map(|v| v.observed.wrapped_fraction),
            energy: r.energy(),
            delta_e: delta
                .iter()
                .find(|d| d.rho == r.rho && d.u == r.u)
                .and_then(|d| d.value),
        })
        .collect();
    v.sort_by(|a, b| a.rho.total_cmp(&b.rho).then(a.u.total_cmp(&b.u)));
    v
}

/// The interval of `v` among the sorted values `all` (through `map`): halfway to each
/// neighbour, as far outwards at the ends.
pub(super) fn cell_edges(all: &[f64], v: f64, map: impl Fn(f64) -> f64) -> (f64, f64) {
    let m: Vec<f64> = all.iter().map(|&a| map(a)).collect();
    let k = all.iter().position(|&a| a == v).unwrap_or(0);
    let half_gap = |j: usize| 0.5 * (m[j + 1] - m[j]);
    let (below, above) = match (k > 0, k + 1 < m.len()) {
        (true, true) => (half_gap(k - 1), half_gap(k)),
        (true, false) => (half_gap(k - 1), half_gap(k - 1)),
        (false, true) => (half_gap(0), half_gap(0)),
        (false, false) => (0.5, 0.5),
    };
    (m[k] - below, m[k] + above)
}

/// The rectangles of the grid states `pick` selects, in (log₁₀ ρ, u).
fn rects(states: &[GridState], pick: impl Fn(&GridState) -> bool) -> Vec<(f64, f64, f64, f64)> {
    let mut rhos: Vec<f64> = states.iter().map(|s| s.rho).collect();
    rhos.dedup();
    states
        .iter()
        .filter(|s| pick(s))
        .map(|s| {
            let us: Vec<f64> = states
                .iter()
                .filter(|t| t.rho == s.rho)
                .map(|t| t.u)
                .collect();
            let (x0, x1) = cell_edges(&rhos, s.rho, f64::log10);
            let (y0, y1) = cell_edges(&us, s.u, |u| u);
            (x0, x1, y0, y1)
        })
        .collect()
}

/// A line of the diagram: a transition `transitions` brackets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Line {
    Half,
    Tight,
    Enveloped,
    Fold,
    LeavesContact,
    DeltaEZero,
}

impl Line {
    const ALL: [Line; 6] = [
        Line::Half,
        Line::Tight,
        Line::Enveloped,
        Line::Fold,
        Line::LeavesContact,
        Line::DeltaEZero,
    ];

    /// Its name in `<name>_lines.csv` (that of the `transitions` field).
    fn key(self) -> &'static str {
        match self {
            Line::Half => "u_half",
            Line::Tight => "u_tight",
            Line::Enveloped => "u_enveloped",
            Line::Fold => "u_fold",
            Line::LeavesContact => "u_leaves_contact",
            Line::DeltaEZero => "u_delta_E_zero",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Line::Half => "x = 1/2",
            Line::Tight => "neck reaches the thickness",
            Line::Enveloped => "E_{env} below every open state",
            Line::Fold => "open branch ends (fold)",
            Line::LeavesContact => "tube: L leaves 2R",
            Line::DeltaEZero => "tube: ΔE = 0",
        }
    }

    /// Palette index: black for x = 1/2, blues for the tube's lines.
    fn color(self) -> usize {
        match self {
            Line::Half => 6,
            Line::Tight => 2,
            Line::Enveloped => 3,
            Line::Fold => 1,
            Line::LeavesContact => 0,
            Line::DeltaEZero => 5,
        }
    }

    fn of(self, t: &Transitions) -> Option<Bracket> {
        match self {
            Line::Half => t.u_half,
            Line::Tight => t.u_tight,
            Line::Enveloped => t.u_enveloped,
            Line::Fold => t.u_fold,
            Line::LeavesContact => t.u_leaves_contact,
            Line::DeltaEZero => t.u_delta_e_zero,
        }
    }
}

/// The lines `which` through the brackets' midpoints.
fn line_series(ts: &[Transitions], which: &[Line]) -> Vec<Series> {
    which
        .iter()
        .filter_map(|&l| {
            let pts: Vec<(f64, f64)> = ts
                .iter()
                .filter_map(|t| Some((t.rho.log10(), l.of(t)?.mid())))
                .collect();
            let s = Series::new(Style::LineMarkers, l.label(), pts).with_color(l.color());
            (!s.points.is_empty()).then_some(s)
        })
        .collect()
}

/// The transitions of every ρ of the tube sweep (its points, thickness and options): an
/// error at one ρ leaves its lines out and is said on stderr.
fn transitions(ctx: &Ctx, tube: &str) -> Vec<Transitions> {
    let Some(sweep) = ctx.study.sweep(tube) else {
        return Vec::new();
    };
    crate::study::transitions::run(&sweep.config)
        .into_iter()
        .filter_map(|t| {
            t.map_err(|e| eprintln!("phases: {e}: its lines are left out"))
                .ok()
        })
        .collect()
}

/// `<name>_lines.csv`: every line's point per ρ with its bracket.
fn lines_csv(ctx: &Ctx, p: &PanelConfig, ts: &[Transitions]) -> Result<(), Error> {
    let mut csv = Csv::new(&["line", "rho", "points", "u", "u_lo", "u_hi"]);
    for l in Line::ALL {
        for t in ts {
            if let Some(b) = l.of(t) {
                let row = [l.key().to_string(), t.rho.to_string(), t.points.to_string()];
                let u = [b.mid(), b.lo, b.hi].map(|v| num(Some(v)));
                csv.row(&[&row[..], &u[..]].concat());
            }
        }
    }
    ctx.csv(&format!("{}_lines", p.name), &csv)
}

/// `<name>_states.csv`: every grid state's class, energy and ΔE.
fn states_csv(ctx: &Ctx, p: &PanelConfig, states: &[GridState]) -> Result<(), Error> {
    let mut csv = Csv::new(&["rho", "u", "class", "wrapped_fraction", "E_1p", "delta_E"]);
    for s in states {
        let class = s.class.map_or("not a physical state", Class::label);
        let row = [s.rho.to_string(), s.u.to_string(), class.to_string()];
        let v = [s.wrapped_fraction, s.energy, s.delta_e].map(num);
        csv.row(&[&row[..], &v[..]].concat());
    }
    ctx.csv(&format!("{}_states", p.name), &csv)
}

/// The phase diagram of sweeps `single` and `tube` (ΔE from `derived`, banded at `levels`
/// in κ): `<name>` shades the classes, `<name>_delta_e` the bands of ΔE.
pub fn phases(
    ctx: &Ctx,
    p: &PanelConfig,
    (single, tube, derived): (&str, &str, &str),
    levels: &[f64],
) -> Result<(), Error> {
    let states = grid(ctx, single, derived);
    states_csv(ctx, p, &states)?;
    let ts = transitions(ctx, tube);
    lines_csv(ctx, p, &ts)?;
    let regions = Class::ALL
        .iter()
        .map(|&c| Region {
            label: c.label().into(),
            fill: c.fill(),
            rects: rects(&states, |s| s.class == Some(c)),
        })
        .filter(|r| !r.rects.is_empty())
        .collect();
    let plot = Plot {
        x_label: p.x_label("log_{10}(ρ/R)"),
        y_label: p.y_label("u"),
        series: line_series(&ts, &Line::ALL),
        regions,
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)?;
    let plot = Plot {
        series: line_series(&ts, &[Line::DeltaEZero, Line::LeavesContact]),
        regions: bands(&states, levels),
        ..plot
    };
    ctx.plot(&format!("{}_delta_e", p.name), &plot)
}

/// The bands of ΔE between `levels` (κ, any order): ΔE ≥ 0 in grey, then darker shades for
/// each level ΔE falls below.
fn bands(states: &[GridState], levels: &[f64]) -> Vec<Region> {
    let mut edges: Vec<f64> = levels.iter().copied().filter(|l| *l < 0.0).collect();
    edges.sort_by(|a, b| b.total_cmp(a));
    edges.insert(0, 0.0);
    let n = edges.len();
    let mut out = vec![Region {
        label: "ΔE ≥ 0 (no gain in the tube)".into(),
        fill: RGBColor(225, 225, 225),
        rects: rects(states, |s| s.delta_e.is_some_and(|d| d >= 0.0)),
    }];
    for (k, &hi) in edges.iter().enumerate() {
        let lo = edges.get(k + 1).copied();
        let inside = |d: f64| d < hi && lo.is_none_or(|lo| d >= lo);
        let label = match lo {
            Some(lo) => format!("{} ≤ ΔE/κ < {}", minus(lo), minus(hi)),
            None => format!("ΔE/κ < {}", minus(hi)),
        };
        out.push(Region {
            label,
            fill: tint(PALETTE[BAND_COLOR], (k + 1) as f64 / n as f64),
            rects: rects(states, |s| s.delta_e.is_some_and(inside)),
        });
    }
    out.into_iter().filter(|r| !r.rects.is_empty()).collect()
}

/// A level with a true minus sign.
fn minus(v: f64) -> String {
    v.to_string().replace('-', "−")
}
