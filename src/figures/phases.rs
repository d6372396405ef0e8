//! The wrapping phase diagram over (log₁₀ ρ, u), or over (key, u) at one ρ for a key the
//! single scene varies (σ̃, m̃, α, t): the single particle's equilibrium by class (weakly
//! wrapped, deeply wrapped with an open neck, tight neck, enveloped), read off the branches
//! `transitions` follows in each column, with the lines where wrapping changes character
//! bracketed to 1e-3, the regions polygons between them; and beside it the map of
//! ΔE = E_tube − E_1p in bands, where the tube beats single wrapping. The sweeps' states
//! are listed with the class the diagram gives them.

use super::Ctx;
use super::regions::{Column, column_line, polygons};
use crate::config::panel::PanelConfig;
use crate::config::{Axis, Values};
use crate::error::Error;
use crate::output::plot::{PALETTE, Plot, Region, Series, tint};
use crate::output::{Csv, num, signed};
use crate::physics::Particle;
use crate::scene::follow::TracePoint;
use crate::scene::transitions::{Bracket, Line as TLine, Transitions};
use crate::study::transitions::Traced;
use crate::study::{Phase, StateRecord};
use plotters::style::RGBColor;
use rayon::prelude::*;

/// The wrapped fraction that separates weak from deep wrapping (the x = 1/2).
const HALF: f64 = 0.5;
/// How strongly a class's colour tints its region (light: the lines stay legible).
const CLASS_TINT: f64 = 0.35;
/// The bands of ΔE are shades of vermillion, so that the blue lines over them stand out.
const BAND_COLOR: usize = 1;
/// The columns are sampled in u at this spacing (finer than the follow's steps of ≤ 0.5,
/// and every edge is then placed on its bracketed line or bisected).
const SAMPLE_DU: f64 = 0.05;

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

/// One state of the (ρ, u) grid (or (key, u)): its class and ΔE there.
struct GridState {
    rho: f64,
    /// Its value of the diagram's key (None for a diagram over ρ).
    value: Option<f64>,
    u: f64,
    class: Option<Class>,
    wrapped_fraction: Option<f64>,
    energy: Option<f64>,
    delta_e: Option<f64>,
}

/// The single sweep's states with ΔE from the derived table, in (ρ, key, u) order.
fn grid(ctx: &Ctx, (single, derived): (&str, &str), along: Option<Axis>) -> Vec<GridState> {
    let delta = ctx.report.derived(derived);
    let mut v: Vec<GridState> = ctx
        .report
        .records(single)
        .iter()
        .map(|r| {
            let value = along.and_then(|a| r.at(a));
            let same = |d: &&crate::study::DerivedRow| {
                d.rho == r.rho && d.u == r.u && along.and_then(|a| d.of(a)) == value
            };
            GridState {
                rho: r.rho,
                value,
                u: r.u,
                class: Class::of(r),
                wrapped_fraction: r.values.as_ref().map(|v| v.observed.wrapped_fraction),
                energy: r.energy(),
                delta_e: delta.iter().find(same).and_then(|d| d.value),
            }
        })
        .collect();
    let key = |g: &GridState| (g.rho, g.value.unwrap_or(0.0), g.u);
    v.sort_by(|a, b| {
        let (a, b) = (key(a), key(b));
        a.0.total_cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.total_cmp(&b.2))
    });
    v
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

/// The lines `which` through the brackets' midpoints, broken where a column lacks them.
fn line_series(ats: &[At], which: &[Line]) -> Vec<Series> {
    which
        .iter()
        .flat_map(|&l| {
            let columns = ats.iter().map(|a| (a.x, l.of(a.t).map(|b| b.mid())));
            column_line(l.label(), l.color(), columns)
        })
        .collect()
}

/// The transitions and branches of every ρ of `rho` (default the tube sweep's) under the
/// tube sweep's points and options, at thickness `t` (default the sweep's): an error at
/// one ρ leaves its column out and is said on stderr.
pub(super) fn traced(ctx: &Ctx, tube: &str, rho: Option<&Values>, t: Option<f64>) -> Vec<Traced> {
    let Some(sweep) = ctx.study.sweep(tube) else {
        return Vec::new();
    };
    let mut cfg = sweep.config.clone();
    if let Some(r) = rho {
        cfg.model.rho = r.clone();
    }
    if let Some(t) = t {
        Axis::MembraneThickness.set(&mut cfg, t);
    }
    let mut out: Vec<Traced> = crate::study::transitions::run_traced(&cfg)
        .into_iter()
        .filter_map(|t| {
            t.map_err(|e| crate::diag!("phases: {e}: its column is left out"))
                .ok()
        })
        .collect();
    out.sort_by(|a, b| a.lines.rho.total_cmp(&b.lines.rho));
    out
}

/// The transitions and branches at ρ = `rho` for every value of `along`, under the tube
/// sweep's points and options, in parallel: an error at one value leaves its column out and
/// is said on stderr.
fn traced_along(
    ctx: &Ctx,
    tube: &str,
    rho: f64,
    (along, values): (Axis, &Values),
) -> Vec<(f64, Traced)> {
    let Some(sweep) = ctx.study.sweep(tube) else {
        return Vec::new();
    };
    let base = &sweep.config;
    values
        .values()
        .par_iter()
        .filter_map(|&v| {
            let mut cfg = base.clone();
            cfg.model.rho = Values::List(vec![rho]);
            along.set(&mut cfg, v);
            let mut one = crate::study::transitions::run_traced(&cfg);
            match one.pop()? {
                Ok(t) => Some((v, t)),
                Err(e) => {
                    crate::diag!("phases: {} = {v}: {e}: its column is left out", along.key());
                    None
                }
            }
        })
        .collect()
}

/// What the diagram knows in one column (a ρ, or a value of its key): the equilibrium's
/// branch, the tube's, E_env.
pub(super) struct At<'a> {
    /// The column's abscissa: log₁₀ ρ, or the key's value.
    x: f64,
    t: &'a Transitions,
    equilibrium: Vec<TracePoint>,
    tube: &'a [TracePoint],
    particle: Particle,
}

impl<'a> At<'a> {
    /// The column of ρ (at log₁₀ ρ).
    pub(super) fn of(t: &'a Traced) -> Self {
        Self::column(t.lines.rho.log10(), t)
    }

    /// The column at abscissa `x`.
    fn column(x: f64, t: &'a Traced) -> Self {
        Self {
            x,
            t: &t.lines,
            equilibrium: t.single.equilibrium(),
            tube: &t.scene,
            particle: Particle::spheroid(t.lines.aspect),
        }
    }

    fn enveloped(&self, u: f64) -> f64 {
        let bilayer = crate::physics::Bilayer {
            sigma: self.t.sigma,
            m: self.t.spontaneous_curvature,
        };
        crate::physics::enveloped(self.particle, self.t.rho, u, bilayer).energy
    }

    /// The single particle's equilibrium at u: the followed branch where it lies below
    /// E_env, else enveloped.
    fn class(&self, u: f64) -> Class {
        let w = self
            .equilibrium
            .windows(2)
            .find(|w| w[0].u <= u && u <= w[1].u);
        let Some((e, x)) = TracePoint::interpolate(&self.equilibrium, u) else {
            return Class::Enveloped;
        };
        let nearer = w.map(|w| if u - w[0].u <= w[1].u - u { w[0] } else { w[1] });
        match () {
            _ if self.enveloped(u) < e => Class::Enveloped,
            _ if nearer.is_some_and(|p| p.tight_neck) => Class::Tight,
            _ if x < HALF => Class::Weak,
            _ => Class::Open,
        }
    }

    /// ΔE = E_tube − E_1p at u, each the lower of its followed branch and E_env.
    pub(super) fn delta_e(&self, u: f64) -> f64 {
        let env = self.enveloped(u);
        let lowest = |trace: &[TracePoint]| {
            TracePoint::interpolate(trace, u).map_or(env, |(e, _)| e.min(env))
        };
        lowest(self.tube) - lowest(&self.equilibrium)
    }
}

/// The u at which the columns are sampled: the span of the branches in steps of
/// [`SAMPLE_DU`].
pub(super) fn samples(span: (f64, f64)) -> Vec<f64> {
    let n = ((span.1 - span.0) / SAMPLE_DU).round() as usize;
    (0..=n)
        .map(|k| (span.0 + k as f64 * SAMPLE_DU).min(span.1))
        .collect()
}

/// The regions of `class` (one polygon set per value it takes) in (x, u), the edges
/// put on the bracketed `lines` where they change class.
fn regions_of<'a, C: Copy + PartialEq>(
    ats: &[At<'a>],
    (span, lines): ((f64, f64), &[TLine]),
    class: impl Fn(&At<'a>, f64) -> C,
) -> Vec<(C, Vec<(f64, f64)>)> {
    let us = samples(span);
    let columns: Vec<Column<C>> = ats
        .iter()
        .map(|a| Column::sampled(a.x, &us, |u| class(a, u), &a.t.mids(lines)))
        .collect();
    polygons(&columns, span)
}

/// `<name>_lines.csv`: every line's point per column (ρ, with the key's value where the
/// diagram has one) with its bracket.
fn lines_csv(ctx: &Ctx, p: &PanelConfig, ats: &[At], along: Option<Axis>) -> Result<(), Error> {
    let mut head = vec!["line", "rho"];
    head.extend(along.map(Axis::column));
    head.extend(["points", "u", "u_lo", "u_hi"]);
    let mut csv = Csv::new(&head);
    for l in Line::ALL {
        for a in ats {
            if let Some(b) = l.of(a.t) {
                let mut row = vec![l.key().to_string(), a.t.rho.to_string()];
                row.extend(along.map(|_| a.x.to_string()));
                row.push(a.t.points.to_string());
                row.extend([b.mid(), b.lo, b.hi].map(|v| num(Some(v))));
                csv.row(&row);
            }
        }
    }
    ctx.csv(&format!("{}_lines", p.name), &csv)
}

/// `<name>_states.csv`: every grid state's class, energy and ΔE, and the class the diagram
/// gives it where its column is one of the diagram's.
fn states_csv(
    ctx: &Ctx,
    p: &PanelConfig,
    (states, ats): (&[GridState], &[At]),
    along: Option<Axis>,
) -> Result<(), Error> {
    let mut head = vec!["rho"];
    head.extend(along.map(Axis::column));
    head.extend([
        "u",
        "class",
        "class_in_diagram",
        "wrapped_fraction",
        "E_1p",
        "delta_E",
        "delta_E_in_diagram",
    ]);
    let mut csv = Csv::new(&head);
    for s in states {
        let class = s.class.map_or("not a physical state", Class::label);
        let column = ats
            .iter()
            .find(|a| a.t.rho == s.rho && s.value.is_none_or(|v| v == a.x));
        let in_diagram = column.map_or("", |a| a.class(s.u).label());
        let mut row = vec![s.rho.to_string()];
        row.extend(s.value.map(|v| v.to_string()));
        row.extend([s.u.to_string(), class.into(), in_diagram.into()]);
        let d = column.map(|a| a.delta_e(s.u));
        row.extend([s.wrapped_fraction, s.energy, s.delta_e, d].map(num));
        csv.row(&row);
    }
    ctx.csv(&format!("{}_states", p.name), &csv)
}

/// The phase diagram of sweeps `single` and `tube` (ΔE from `derived`, banded at `levels`
/// in κ) on the ρ of `rho` (default the tube sweep's), or with `along` over the values of
/// that key at the one ρ of `rho`: `<name>` shades the classes, `<name>_delta_e` the bands
/// of ΔE.
pub fn phases(
    ctx: &Ctx,
    p: &PanelConfig,
    (single, tube, derived): (&str, &str, &str),
    (levels, rho): (&[f64], Option<&Values>),
    along: Option<(Axis, &Values)>,
) -> Result<(), Error> {
    let (traced, x_label) = match (along, rho.map(Values::values).as_deref()) {
        (Some(a), Some(&[r])) => {
            let mut t = traced_along(ctx, tube, r, a);
            t.sort_by(|p, q| p.0.total_cmp(&q.0));
            (t, a.0.label().to_string())
        }
        _ => {
            let t = traced(ctx, tube, rho, None);
            let columns = t.into_iter().map(|t| (t.lines.rho.log10(), t)).collect();
            (columns, "log_{10}(ρ/R)".to_string())
        }
    };
    let ats: Vec<At> = traced.iter().map(|(x, t)| At::column(*x, t)).collect();
    let key = along.map(|a| a.0);
    states_csv(ctx, p, (&grid(ctx, (single, derived), key), &ats), key)?;
    lines_csv(ctx, p, &ats, key)?;
    let span = ats.first().map_or((0.0, 1.0), |a| a.t.span);
    // The single particle's lines bound its classes (a tube's line is no edge of them).
    let classes = regions_of(&ats, (span, &TLine::SINGLE), At::class);
    let regions = Class::ALL
        .iter()
        .map(|&c| Region {
            label: c.label().into(),
            fill: c.fill(),
            polygons: of_class(&classes, c),
        })
        .filter(|r| !r.polygons.is_empty())
        .collect();
    let plot = Plot {
        x_label: p.x_label(&x_label),
        y_label: p.y_label("u"),
        series: line_series(&ats, &Line::ALL),
        regions,
        y_range: Some(span),
        ..Plot::default()
    };
    ctx.plot(&p.name, &plot)?;
    let plot = Plot {
        series: line_series(&ats, &[Line::DeltaEZero, Line::LeavesContact]),
        regions: bands(&ats, span, levels),
        ..plot
    };
    ctx.plot(&format!("{}_delta_e", p.name), &plot)
}

/// The polygons of class `c`.
fn of_class<C: PartialEq>(all: &[(C, Vec<(f64, f64)>)], c: C) -> Vec<Vec<(f64, f64)>> {
    all.iter()
        .filter(|(k, _)| *k == c)
        .map(|(_, p)| p.clone())
        .collect()
}

/// The bands of ΔE between `levels` (κ, any order): ΔE ≥ 0 in grey, then darker shades for
/// each level ΔE falls below.
fn bands(ats: &[At], span: (f64, f64), levels: &[f64]) -> Vec<Region> {
    let mut edges: Vec<f64> = levels.iter().copied().filter(|l| *l < 0.0).collect();
    edges.sort_by(|a, b| b.total_cmp(a));
    edges.insert(0, 0.0);
    let n = edges.len();
    let band = |a: &At, u: f64| {
        let d = a.delta_e(u);
        edges.iter().take_while(|&&e| d < e).count()
    };
    // Where ΔE turns negative is bracketed; the levels' edges are bisected.
    let polys = regions_of(ats, (span, &[TLine::DeltaEZero]), band);
    let mut out = vec![Region {
        label: "ΔE ≥ 0 (no gain in the tube)".into(),
        fill: RGBColor(225, 225, 225),
        polygons: of_class(&polys, 0),
    }];
    for (k, &hi) in edges.iter().enumerate() {
        let label = match edges.get(k + 1) {
            Some(lo) => format!("{} ≤ ΔE/κ < {}", signed(*lo), signed(hi)),
            None => format!("ΔE/κ < {}", signed(hi)),
        };
        out.push(Region {
            label,
            fill: tint(PALETTE[BAND_COLOR], (k + 1) as f64 / n as f64),
            polygons: of_class(&polys, k + 1),
        });
    }
    out.into_iter().filter(|r| !r.polygons.is_empty()).collect()
}
