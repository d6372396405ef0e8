//! The single particle's wrapping diagram over (key, u) for a key it can vary (the tension
//! σ̃, the aspect α, the thickness t): for each (ρ, value) the branch followed up from weak
//! wrapping and, past the jump where it ends, the deeply wrapped branch followed down to its
//! own end, with the transitions between them bracketed to 1e-3 (`transitions`). Drawn as E
//! and x against u at one ρ (both branches, their jumps), and as the (key, u) diagram of
//! each ρ: the lowest state's class, the two spinodals, the crossing of the branches and of
//! E_env, and the contact limit's onset (with Deserno's values under tension).

use super::Ctx;
use super::panel::PanelConfig;
use super::phases::cell_edges;
use crate::config::{Axis, Config};
use crate::error::Error;
use crate::output::plot::{PALETTE, Plot, Region, Series, Style, tint};
use crate::output::{Csv, num};
use crate::scene::follow::TracePoint;
use crate::scene::single::Single;
use crate::scene::transitions::{self, Bracket, Span, Traces, Transitions};
use crate::scene::{Scene, Spec};
use plotters::style::RGBColor;
use rayon::prelude::*;

/// Deserno's contact-adhesion theory (Phys. Rev. E 69, 031903, 2004; his w̃ = 2u) at
/// σ̃ = 1: the envelopment transition and the partially wrapped branch's spinodal, ρ → 0.
const DESERNO_SIGMA: f64 = 1.0;
const DESERNO_U_ENV: f64 = 3.0710;
const DESERNO_U_SPINODAL: f64 = 3.7321;
/// In the contact limit a sphere binds from u = 2 for every σ̃ (model.md); a spheroid's tip
/// of curvature α from 2α².
const CONTACT_ONSET: f64 = 2.0;
/// The diagram's classes are read off the branches on a grid of this spacing in u (finer
/// than the branches' steps of ≤ 0.1, coarser than the lines' brackets).
const DIAGRAM_DU: f64 = 0.05;
/// At finite ρ no state is unbound: below this wrapped fraction it is barely bound (the
/// contact limit's unbound state).
const BOUND_FRACTION: f64 = 0.1;
/// At and above this wrapped fraction a state is enveloped for the diagram (the follow's
/// [`crate::scene::follow::ENVELOPING_FRACTION`]).
const ENVELOPED_FRACTION: f64 = crate::scene::follow::ENVELOPING_FRACTION;
/// How strongly a class's colour tints its region.
const CLASS_TINT: f64 = 0.35;

/// The branches and transitions of one (ρ, value of the key).
struct Computed {
    rho: f64,
    /// The key's value.
    value: f64,
    /// The state's tension and particle (whichever the key is).
    sigma: f64,
    particle: crate::physics::Particle,
    t: Transitions,
    traces: Traces,
}

/// The branches of ρ with `along` at `value`, under the settings of `cfg`, over `span`.
fn compute(
    cfg: &Config,
    (along, value): (Axis, f64),
    rho: f64,
    span: Span,
) -> Result<Computed, String> {
    let mut cfg = cfg.clone();
    along.set(&mut cfg, value);
    let spec = Spec::with_options(rho, span.start, cfg.grid.points, Single::options(&cfg));
    let (t, traces) = transitions::single_in(&spec, &cfg.solver, span)
        .map_err(|e| format!("ρ = {rho}, {} = {value}: {e}", along.key()))?;
    Ok(Computed {
        rho,
        value,
        sigma: spec.options.sigma,
        particle: spec.options.particle,
        t,
        traces,
    })
}

/// Every (ρ, value) of the panel, in parallel; one that fails is said on stderr and left
/// out.
fn compute_all(
    cfg: &Config,
    along: Axis,
    rhos: &[f64],
    values: &[f64],
    span: Span,
) -> Vec<Computed> {
    let pairs: Vec<(f64, f64)> = rhos
        .iter()
        .flat_map(|&r| values.iter().map(move |&v| (r, v)))
        .collect();
    pairs
        .par_iter()
        .map(|&(r, v)| compute(cfg, (along, v), r, span))
        .collect::<Vec<_>>()
        .into_iter()
        .filter_map(|c| c.map_err(|e| eprintln!("transitions: {e}: left out")).ok())
        .collect()
}

/// A line of the diagram: a transition `transitions` brackets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Line {
    Half,
    Switch,
    Enveloped,
    Jump,
    Unwrap,
    Fold,
}

impl Line {
    const ALL: [Line; 6] = [
        Line::Half,
        Line::Switch,
        Line::Enveloped,
        Line::Jump,
        Line::Unwrap,
        Line::Fold,
    ];

    /// Its name in `<name>_lines.csv` (that of the `transitions` field).
    fn key(self) -> &'static str {
        match self {
            Line::Half => "u_half",
            Line::Switch => "u_switch",
            Line::Enveloped => "u_enveloped",
            Line::Jump => "u_jump",
            Line::Unwrap => "u_unwrap",
            Line::Fold => "u_fold",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Line::Half => "x = 1/2",
            Line::Switch => "deep branch below partial",
            Line::Enveloped => "E_{env} below every open state",
            Line::Jump => "partial branch ends",
            Line::Unwrap => "deep branch ends",
            Line::Fold => "open branch ends (fold)",
        }
    }

    /// Palette index.
    fn color(self) -> usize {
        match self {
            Line::Half => 6,
            Line::Switch => 1,
            Line::Enveloped => 3,
            Line::Jump => 0,
            Line::Unwrap => 2,
            Line::Fold => 4,
        }
    }

    fn of(self, t: &Transitions) -> Option<Bracket> {
        match self {
            Line::Half => t.u_half,
            Line::Switch => t.u_switch,
            Line::Enveloped => t.u_enveloped,
            Line::Jump => t.u_jump,
            Line::Unwrap => t.u_unwrap,
            Line::Fold => t.u_fold,
        }
    }
}

/// `<name>_lines.csv`: every line's point per (ρ, value) with its bracket.
fn lines_csv(ctx: &Ctx, p: &PanelConfig, along: Axis, all: &[Computed]) -> Result<(), Error> {
    let head = ["line", "rho", along.column(), "points", "u", "u_lo", "u_hi"];
    let mut csv = Csv::new(&head);
    for l in Line::ALL {
        for c in all {
            if let Some(b) = l.of(&c.t) {
                let row = [l.key(), &c.rho.to_string(), &c.value.to_string()].map(String::from);
                let u = [b.mid(), b.lo, b.hi].map(|v| num(Some(v)));
                csv.row(&[&row[..], &[c.t.points.to_string()], &u[..]].concat());
            }
        }
    }
    ctx.csv(&format!("{}_lines", p.name), &csv)
}

/// `<name>_branches.csv`: every state along both branches of every (ρ, value).
fn branches_csv(ctx: &Ctx, p: &PanelConfig, along: Axis, all: &[Computed]) -> Result<(), Error> {
    let cols = [
        "rho",
        along.column(),
        "branch",
        "u",
        "E",
        "wrapped_fraction",
        "neck_radius",
    ];
    let mut csv = Csv::new(&cols);
    for c in all {
        for (branch, trace) in [("partial", c.traces.partial()), ("deep", c.traces.deep())] {
            for q in trace.iter() {
                let id = [c.rho.to_string(), c.value.to_string(), branch.to_string()];
                let v = [
                    Some(q.u),
                    Some(q.energy),
                    Some(q.wrapped_fraction),
                    q.neck_radius,
                ];
                csv.row(&[&id[..], &v.map(num)[..]].concat());
            }
        }
    }
    ctx.csv(&format!("{}_branches", p.name), &csv)
}

/// E (or x) against u for the listed values at one ρ: the partially wrapped branch solid,
/// the deep one dashed, a colour per value.
fn branch_plot(
    ctx: &Ctx,
    p: &PanelConfig,
    (along, at): (Axis, Vec<&Computed>),
    (suffix, y_label, value): (&str, &str, fn(&TracePoint) -> f64),
) -> Result<(), Error> {
    let mut series = Vec::new();
    for (k, c) in at.iter().enumerate() {
        let pts = |t: &[TracePoint]| t.iter().map(|q| (q.u, value(q))).collect::<Vec<_>>();
        let label = format!("{} = {}", along.symbol(), c.value);
        series.push(Series::line(label.clone(), pts(c.traces.partial())).with_color(k));
        if !c.traces.deep().is_empty() {
            let deep = Series::new(
                Style::Dashed,
                format!("{label} (deep)"),
                pts(c.traces.deep()),
            );
            series.push(deep.with_color(k));
        }
    }
    let plot = Plot {
        x_label: p.x_label("u"),
        y_label: y_label.into(),
        series,
        ..Plot::default()
    };
    ctx.plot(&format!("{}_{suffix}", p.name), &plot)
}

/// What the lowest state at a point of the diagram is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Class {
    Barely,
    Partial,
    /// x ≥ 0.9: the deeply wrapped open state or the enveloped one (x = 1).
    Deep,
}

impl Class {
    const ALL: [Class; 3] = [Class::Barely, Class::Partial, Class::Deep];

    fn of(x: f64) -> Class {
        match x {
            x if x < BOUND_FRACTION => Class::Barely,
            x if x < ENVELOPED_FRACTION => Class::Partial,
            _ => Class::Deep,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Class::Barely => "barely bound (x < 0.1)",
            Class::Partial => "partially wrapped",
            Class::Deep => "deeply wrapped or enveloped (x ≥ 0.9)",
        }
    }

    fn fill(self) -> RGBColor {
        match self {
            Class::Barely => RGBColor(225, 225, 225),
            Class::Partial => tint(PALETTE[5], CLASS_TINT),
            Class::Deep => tint(PALETTE[4], CLASS_TINT),
        }
    }
}

/// The class of the lowest state at u: of the two branches where they reach, and the
/// enveloped state (closed form, x = 1), which a branch that jumps lands on where no deep
/// branch was found.
fn lowest_class(c: &Computed, u: f64) -> Class {
    let env = crate::physics::enveloped(c.particle, c.rho, u, c.sigma).energy;
    let at_u = TracePoint::interpolate;
    let (a, b) = (at_u(c.traces.partial(), u), at_u(c.traces.deep(), u));
    let best = [a, b]
        .into_iter()
        .flatten()
        .fold((env, 1.0), |m, s| if s.0 < m.0 { s } else { m });
    Class::of(best.1)
}

/// The regions of the (key, u) diagram of one ρ: a cell per value and step of
/// [`DIAGRAM_DU`].
fn regions(at: &[&Computed], values: &[f64], span: Span) -> Vec<Region> {
    let steps = ((span.end - span.start) / DIAGRAM_DU).round() as usize;
    let mut rects: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new(); Class::ALL.len()];
    for c in at {
        let (x0, x1) = cell_edges(values, c.value, |s| s);
        for j in 0..=steps {
            let u = span.start + j as f64 * DIAGRAM_DU;
            let class = lowest_class(c, u);
            let k = Class::ALL.iter().position(|&k| k == class).unwrap_or(0);
            let half = 0.5 * DIAGRAM_DU;
            rects[k].push((x0, x1, (u - half).max(span.start), (u + half).min(span.end)));
        }
    }
    Class::ALL
        .iter()
        .zip(rects)
        .filter(|(_, r)| !r.is_empty())
        .map(|(c, rects)| Region {
            label: c.label().into(),
            fill: c.fill(),
            rects,
        })
        .collect()
}

/// The contact limit's references on a diagram over `along` of the states `at`, within
/// `span`: the onset of binding at the tip, u = 2α² (where a cap's bending 2M² per area is
/// paid by u; 2 for spheres, at every σ̃ and t), and under tension Deserno's values.
fn contact_limit(along: Axis, at: &[&Computed], span: Span) -> Vec<Series> {
    let onset = |c: &&Computed| (c.value, CONTACT_ONSET * c.particle.aspect.powi(2));
    let pts: Vec<(f64, f64)> = at.iter().map(onset).filter(|p| p.1 <= span.end).collect();
    let label = match along {
        Axis::Aspect => "ρ → 0: binding at the tip from u = 2α^{2}",
        _ => "ρ → 0: binding from u = 2",
    };
    let mut out = vec![Series::reference(label, pts)];
    if along == Axis::Sigma && at.iter().all(|c| c.particle.is_sphere()) {
        let deserno = vec![
            (DESERNO_SIGMA, DESERNO_U_ENV),
            (DESERNO_SIGMA, DESERNO_U_SPINODAL),
        ];
        let s = Series::new(Style::Markers, "Deserno (2004), ρ → 0", deserno);
        out.push(s.with_color(6));
    }
    out
}

/// The diagram of one ρ: classes, lines against the key, the contact limit's references.
fn diagram(
    ctx: &Ctx,
    p: &PanelConfig,
    (along, rho): (Axis, f64),
    at: &[&Computed],
    span: Span,
) -> Result<(), Error> {
    let values: Vec<f64> = at.iter().map(|c| c.value).collect();
    // (x = 1/2 is left to the phase diagram: black is Deserno's here.)
    let drawn = Line::ALL.iter().filter(|&&l| l != Line::Half);
    let mut series: Vec<Series> = drawn
        .filter_map(|&l| {
            let pts: Vec<(f64, f64)> = at
                .iter()
                .filter_map(|c| Some((c.value, l.of(&c.t)?.mid())))
                .collect();
            let s = Series::new(Style::LineMarkers, l.label(), pts).with_color(l.color());
            (!s.points.is_empty()).then_some(s)
        })
        .collect();
    series.extend(contact_limit(along, at, span));
    let plot = Plot {
        x_label: p.x_label(along.label()),
        y_label: p.y_label("u"),
        series,
        regions: regions(at, &values, span),
        y_range: Some((span.start, span.end)),
        ..Plot::default()
    };
    ctx.plot(&format!("{}_diagram_rho_{rho}", p.name), &plot)
}

/// The panel: branches and transitions of every (ρ, value of `along`) under the settings of
/// sweep `sweep`, followed over u = [start, end]; `<name>_energy` and `<name>_fraction` at
/// `branches_rho` for the values `branches`, a `<name>_diagram_rho_<ρ>` per ρ, and the
/// tables.
pub fn diagrams(
    ctx: &Ctx,
    p: &PanelConfig,
    (sweep, along): (&str, Axis),
    (rhos, values): (&[f64], &[f64]),
    u: [f64; 2],
    (branches_rho, branches): (f64, &[f64]),
) -> Result<(), Error> {
    let Some(base) = ctx.study.sweep(sweep) else {
        return Ok(());
    };
    let span = Span {
        start: u[0],
        end: u[1],
    };
    let all = compute_all(&base.config, along, rhos, values, span);
    lines_csv(ctx, p, along, &all)?;
    branches_csv(ctx, p, along, &all)?;
    let pick = |c: &&Computed| c.rho == branches_rho && branches.contains(&c.value);
    let at: Vec<&Computed> = all.iter().filter(pick).collect();
    let energy: fn(&TracePoint) -> f64 = |q| q.energy;
    let fraction: fn(&TracePoint) -> f64 = |q| q.wrapped_fraction;
    branch_plot(ctx, p, (along, at.clone()), ("energy", "E_{1p}/κ", energy))?;
    branch_plot(
        ctx,
        p,
        (along, at),
        ("fraction", "wrapped fraction x", fraction),
    )?;
    for &rho in rhos {
        let at: Vec<&Computed> = all.iter().filter(|c| c.rho == rho).collect();
        if !at.is_empty() {
            diagram(ctx, p, (along, rho), &at, span)?;
        }
    }
    Ok(())
}
