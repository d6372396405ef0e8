//! The single particle's wrapping diagram over (key, u) for a key it can vary (the tension
//! σ̃, the aspect α, the thickness t): for each (ρ, value) the branch followed up from weak
//! wrapping and, past the jump where it ends, the deeply wrapped branch followed down to its
//! own end, with the transitions between them bracketed to 1e-3 (`transitions`). Drawn as E
//! and x against u at one ρ (both branches, their jumps), and as the (key, u) diagram of
//! each ρ: the lowest state's class, the two spinodals, the crossing of the branches and of
//! E_env, and the contact limit's onset (with Deserno's values under tension).

use super::Ctx;
use super::limit::{Limit, extrapolate};
use super::regions::{Column, column_line, polygons};
use crate::config::panel::{ContactLimit, PanelConfig};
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
    /// The state's tension and spontaneous curvature, and its particle (whichever the key
    /// is).
    bilayer: crate::physics::Bilayer,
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
        bilayer: Single::bilayer(&spec.options),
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
        .filter_map(|c| {
            c.map_err(|e| crate::diag!("transitions: {e}: left out"))
                .ok()
        })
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

/// E_env of `c` where it is the lowest state, from the first u of `span` (on the diagram's
/// grid) where it is to where it stops being so: the equilibrium past both branches.
fn enveloped_run(c: &Computed, span: Span) -> Vec<(f64, f64)> {
    let steps = ((span.end - span.start) / DIAGRAM_DU).round() as usize;
    let at = |j: usize| (span.start + j as f64 * DIAGRAM_DU).min(span.end);
    let lowest = |u: f64| {
        let env = crate::physics::enveloped(c.particle, c.rho, u, c.bilayer).energy;
        let branches = [c.traces.partial(), c.traces.deep()];
        let open = branches.map(|t| TracePoint::interpolate(t, u).map(|(e, _)| e));
        open.into_iter()
            .flatten()
            .all(|e| env < e)
            .then_some((u, env))
    };
    (0..=steps)
        .map(at)
        .skip_while(|&u| lowest(u).is_none())
        .map_while(lowest)
        .collect()
}

/// E (or x) against u for the listed values at one ρ: the partially wrapped branch solid,
/// the deep one dashed, a colour per value; with `enveloped`, E_env dotted where it is the
/// lowest state.
fn branch_plot(
    ctx: &Ctx,
    p: &PanelConfig,
    (along, at, span): (Axis, Vec<&Computed>, Option<Span>),
    (suffix, y_label, value): (&str, &str, fn(&TracePoint) -> f64),
) -> Result<(), Error> {
    let mut series = Vec::new();
    if let Some(span) = span {
        for (k, c) in at.iter().enumerate() {
            let run = enveloped_run(c, span);
            let label = match series.is_empty() {
                true => "E_{env} where lowest (dotted)",
                false => "",
            };
            if !run.is_empty() {
                series.push(Series::new(Style::Dotted, label, run).with_color(k));
            }
        }
    }
    for (k, c) in at.iter().enumerate() {
        let pts = |t: &[TracePoint]| t.iter().map(|q| (q.u, value(q))).collect::<Vec<_>>();
        let label = format!("{} = {}", along.symbol(), crate::output::signed(c.value));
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
    let env = crate::physics::enveloped(c.particle, c.rho, u, c.bilayer).energy;
    let at_u = TracePoint::interpolate;
    let (a, b) = (at_u(c.traces.partial(), u), at_u(c.traces.deep(), u));
    let best = [a, b]
        .into_iter()
        .flatten()
        .fold((env, 1.0), |m, s| if s.0 < m.0 { s } else { m });
    Class::of(best.1)
}

/// The regions of the (key, u) diagram of one ρ: each value's column of classes, sampled
/// every [`DIAGRAM_DU`] with its edges on the bracketed lines, joined value to value.
fn regions(at: &[&Computed], span: Span) -> Vec<Region> {
    let steps = ((span.end - span.start) / DIAGRAM_DU).round() as usize;
    let us: Vec<f64> = (0..=steps)
        .map(|j| (span.start + j as f64 * DIAGRAM_DU).min(span.end))
        .collect();
    let mut columns: Vec<Column<Class>> = at
        .iter()
        .map(|c| {
            let lines = c.t.mids(&transitions::Line::SINGLE);
            Column::sampled(c.value, &us, |u| lowest_class(c, u), &lines)
        })
        .collect();
    columns.sort_by(|a, b| a.x.total_cmp(&b.x));
    let polys = polygons(&columns, (span.start, span.end));
    Class::ALL
        .iter()
        .map(|&k| Region {
            label: k.label().into(),
            fill: k.fill(),
            polygons: polys
                .iter()
                .filter(|(c, _)| *c == k)
                .map(|(_, p)| p.clone())
                .collect(),
        })
        .filter(|r| !r.polygons.is_empty())
        .collect()
}

/// The contact limit's references on a diagram over `along` of the states `at`, within
/// `span`: the onset of binding at the tip, u = 2α² (where a cap's bending 2M² per area is
/// paid by u; 2 for spheres, at every σ̃, m̃ and t), along m̃ at σ̃ = 0 the derived engulfment
/// limit, and under tension Deserno's values.
fn contact_limit(along: Axis, at: &[&Computed], span: Span) -> Vec<Series> {
    let onset = |c: &&Computed| (c.value, CONTACT_ONSET * c.particle.aspect.powi(2));
    let pts: Vec<(f64, f64)> = at.iter().map(onset).filter(|p| p.1 <= span.end).collect();
    let label = match along {
        Axis::Aspect => "ρ → 0: binding at the tip from u = 2α^{2}",
        _ => "ρ → 0: binding from u = 2",
    };
    let mut out = vec![Series::reference(label, pts)];
    let flat_spheres = at
        .iter()
        .all(|c| c.particle.is_sphere() && c.bilayer.sigma == 0.0);
    if along == Axis::SpontaneousCurvature && flat_spheres {
        let engulfed = |c: &&Computed| (c.value, crate::physics::engulfment_limit(c.value));
        let inside = |p: &(f64, f64)| (span.start..=span.end).contains(&p.1);
        let pts: Vec<(f64, f64)> = at.iter().map(engulfed).filter(inside).collect();
        let label = "ρ → 0 (derived): engulfed stable from u = 2(1 − 2mR)^{2}";
        out.push(Series::new(Style::Dashed, label, pts).with_color(5));
    }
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

/// The lines whose contact limit is extrapolated: the two branches' ends and their crossing.
const LIMIT_LINES: [Line; 3] = [Line::Switch, Line::Jump, Line::Unwrap];

/// One line's contact limit at one value of the key.
struct LineLimit {
    line: Line,
    value: f64,
    /// u at the three ρ, largest ρ first.
    at: [(f64, f64); 3],
    limit: Result<Limit, &'static str>,
}

/// The contact limit of every line of [`LIMIT_LINES`] at every value where all three ρ have
/// it, from branches under `cfg` at `c.points`.
fn contact_limits(
    cfg: &Config,
    along: Axis,
    c: &ContactLimit,
    (values, span): (&[f64], Span),
) -> Vec<LineLimit> {
    let mut cfg = cfg.clone();
    if let Some(n) = c.points {
        cfg.grid.points = n;
    }
    let values = c.values.as_ref().map_or(values.to_vec(), |v| v.values());
    let all = compute_all(&cfg, along, &c.rho, &values, span);
    let mut out = Vec::new();
    for &value in &values {
        for line in LIMIT_LINES {
            let u_at = |r: f64| {
                let c = all.iter().find(|k| k.rho == r && k.value == value)?;
                Some((r, line.of(&c.t)?.mid()))
            };
            if let [Some(a), Some(b), Some(d)] = [0, 1, 2].map(|k| u_at(c.rho[k])) {
                let at = [a, b, d];
                out.push(LineLimit {
                    line,
                    value,
                    at,
                    limit: extrapolate(at),
                });
            }
        }
    }
    out
}

/// `<name>_contact_limit.csv`: each line's u at the three ρ, its limit, fitted order and
/// first-order limit, or why it has none.
fn limits_csv(ctx: &Ctx, p: &PanelConfig, along: Axis, ls: &[LineLimit]) -> Result<(), Error> {
    let Some(first) = ls.first() else {
        return Ok(());
    };
    let at: Vec<String> = first.at.iter().map(|(r, _)| format!("u_rho_{r}")).collect();
    let mut head = vec!["line", along.column()];
    head.extend(at.iter().map(String::as_str));
    head.extend([
        "u_limit",
        "order",
        "u_limit_first_order",
        "no_limit_because",
    ]);
    let mut csv = Csv::new(&head);
    for l in ls {
        let mut row = vec![l.line.key().to_string(), l.value.to_string()];
        row.extend(l.at.iter().map(|&(_, u)| num(Some(u))));
        match l.limit {
            Ok(m) => row.extend([m.value, m.order, m.first_order].map(|v| num(Some(v)))),
            Err(_) => row.extend([String::new(), String::new(), String::new()]),
        }
        row.push(l.limit.err().unwrap_or_default().to_string());
        csv.row(&row);
    }
    ctx.csv(&format!("{}_contact_limit", p.name), &csv)
}

/// The extrapolated limits as dashed lines in their line's colour (a line needs two values
/// with a limit; a lone one stays in the table).
fn limit_series(ls: &[LineLimit], span: Span) -> Vec<Series> {
    LIMIT_LINES
        .iter()
        .filter_map(|&line| {
            let pts: Vec<(f64, f64)> = ls
                .iter()
                .filter(|l| l.line == line)
                .filter_map(|l| Some((l.value, l.limit.ok()?.value)))
                .filter(|p| (span.start..=span.end).contains(&p.1))
                .collect();
            let label = format!("{}, ρ → 0 (extrapolated)", line.label());
            let s = Series::new(Style::Dashed, label, pts).with_color(line.color());
            (s.points.len() >= 2).then_some(s)
        })
        .collect()
}

/// The diagram of one ρ: classes, lines against the key, the contact limit's references.
fn diagram(
    ctx: &Ctx,
    p: &PanelConfig,
    (along, rho): (Axis, f64),
    (at, limits): (&[&Computed], &[Series]),
    span: Span,
) -> Result<(), Error> {
    // (x = 1/2 is left to the phase diagram: black is Deserno's here.)
    let drawn = Line::ALL.iter().filter(|&&l| l != Line::Half);
    let mut series: Vec<Series> = drawn
        .flat_map(|&l| {
            let columns = at.iter().map(|c| (c.value, l.of(&c.t).map(|b| b.mid())));
            column_line(l.label(), l.color(), columns)
        })
        .collect();
    series.extend(limits.iter().cloned());
    series.extend(contact_limit(along, at, span));
    let plot = Plot {
        x_label: p.x_label(along.label()),
        y_label: p.y_label("u"),
        series,
        regions: regions(at, span),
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
    limit: Option<&ContactLimit>,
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
    let energies = (along, at.clone(), Some(span));
    branch_plot(ctx, p, energies, ("energy", "E_{1p}/κ", energy))?;
    branch_plot(
        ctx,
        p,
        (along, at, None),
        ("fraction", "wrapped fraction x", fraction),
    )?;
    let limits = match limit {
        Some(c) => contact_limits(&base.config, along, c, (values, span)),
        None => Vec::new(),
    };
    limits_csv(ctx, p, along, &limits)?;
    let dashed = limit_series(&limits, span);
    for &rho in rhos {
        let at: Vec<&Computed> = all.iter().filter(|c| c.rho == rho).collect();
        if !at.is_empty() {
            diagram(ctx, p, (along, rho), (&at, &dashed), span)?;
        }
    }
    Ok(())
}
