//! Scene `tube`: the central particle of a long periodic tube (model.md, scene 2). Particles
//! of radius 1 sit at z = kL; one period is symmetric about the particle, so half a period,
//! z ∈ [0, L/2], in chart 1 describes it: r(z) with r′(0) = r′(L/2) = 0 by mirror ghosts.
//! The spacing L is a variable (L/2 is the piece's end) with the hard-sphere bound L ≥ 2R,
//! or pinned; the adhesion includes every image particle whose potential can reach the half
//! period (d < 20ρ at L = 2R). Energy per particle = energy of one period.

use super::better;
use super::curve::{
    Adhesion, CLEARANCE_DEPTH, Chart, Clearance, Locals, MAX_CHART_SLOPE, NodeEnergy, Part, Piece,
    SlopeLimit, Src,
};
use super::shape::Shape;
use crate::mesh::Mapping;
use crate::nlp::{ConstraintKind, Nlp};
use crate::observe::{DensitySample, wrapped_fraction};
use crate::sqp::{Settings, Solution, Sqp};
use serde::Serialize;

/// How the spacing is treated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// L free, with L ≥ 2R if `hard_sphere` (else L ≥ R).
    Free { hard_sphere: bool },
    /// L fixed.
    Pinned(f64),
}

/// What defines a tube state besides its start.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TubeSpec {
    pub rho: f64,
    pub u: f64,
    /// Points on the half period.
    pub points: usize,
    pub neck_min: f64,
    pub spacing: Spacing,
}

impl TubeSpec {
    pub fn new(rho: f64, u: f64, points: usize) -> Self {
        Self {
            rho,
            u,
            points,
            neck_min: 0.005,
            spacing: Spacing::Free { hard_sphere: true },
        }
    }
}

/// Where a failed cold start continues from.
pub const FALLBACK_U: f64 = 2.0;

/// The image particles (multiples k of L, k ≠ 0) within 20ρ of the half period at L = 2R.
pub fn images(rho: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for k in -10i32..=10 {
        if k == 0 {
            continue;
        }
        // Nearest distance from z ∈ [0, L/2] to the particle at kL, minus its radius.
        let d = if k > 0 {
            (k as f64 - 0.5) * 2.0 - 1.0
        } else {
            -(k as f64) * 2.0 - 1.0
        };
        if d < 20.0 * rho {
            out.push(k as f64);
        }
    }
    out
}

/// A built tube problem.
pub struct TubeModel {
    pub spec: TubeSpec,
    pub piece: Piece,
    pub nlp: Nlp,
    pub energy: NodeEnergy,
    /// The variable holding L/2.
    pub half_spacing: usize,
}

impl TubeModel {
    pub fn build(spec: &TubeSpec) -> Self {
        let n = spec.points - 1;
        let hl = n + 1;
        let free: Vec<Src> = (0..=n).map(Src::Var).collect();
        let piece = Piece::new(
            Chart::RofZ,
            free,
            Src::Const(0.0),
            Src::Var(hl),
            Mapping::Uniform,
        )
        .with_ghosts(Some(Src::Var(1)), Some(Src::Var(n - 1)))
        .with_spacing(hl, 2.0);
        let energy = NodeEnergy {
            adhesion: Adhesion {
                u: spec.u,
                rho: spec.rho,
                centres: vec![0.0],
                images: images(spec.rho),
            },
            part: Part::Total,
        };
        let mut nlp = Nlp::new(n + 2);
        let mut inst = Vec::new();
        for i in 0..=n {
            let mut loc = Locals::default();
            let g = piece.geom(i, &mut loc);
            // Both halves of the period.
            inst.push((loc.vars, (g, 2.0 * piece.weight(i))));
        }
        nlp.add_local_objective(energy.clone(), inst);
        for (name, image) in [
            ("clearance.central", None),
            ("clearance.neighbour", Some(1.0)),
        ] {
            let rows: Vec<_> = (0..=n)
                .map(|i| {
                    let mut loc = Locals::default();
                    let g = piece.geom_value(i, &mut loc);
                    (loc.vars, g)
                })
                .collect();
            let term = Clearance {
                centre: 0.0,
                d_min: -CLEARANCE_DEPTH * spec.rho,
                image,
                moving: None,
            };
            nlp.add_local_constraints(name, ConstraintKind::Inequality, term, rows);
        }
        nlp.add_local_constraints(
            "slope",
            ConstraintKind::Inequality,
            SlopeLimit {
                max_slope: MAX_CHART_SLOPE,
            },
            piece.slope_rows(),
        );
        for i in 0..=n {
            nlp.set_bounds(i, spec.neck_min, f64::INFINITY)
                .set_name(i, format!("r[{i}]"))
                .set_metric(i, 2.0 * piece.weight(i));
        }
        let (lo, hi, name) = half_spacing_bounds(spec.spacing);
        nlp.set_bounds(hl, lo, hi).set_name(hl, name);
        TubeModel {
            spec: spec.clone(),
            piece,
            nlp,
            energy,
            half_spacing: hl,
        }
    }

    /// The start vector from a half-period profile r(z) on [0, L/2].
    pub fn initial(&self, half: f64, r: impl Fn(f64) -> f64) -> Vec<f64> {
        let n = self.piece.n();
        let mut x: Vec<f64> = (0..=n)
            .map(|i| r(self.piece.map_at(i).0 * half).max(self.spec.neck_min))
            .collect();
        x.push(half);
        x
    }
}

/// Bounds on L/2 and their name in the active set.
fn half_spacing_bounds(spacing: Spacing) -> (f64, f64, &'static str) {
    match spacing {
        Spacing::Free { hard_sphere: true } => (1.0, f64::INFINITY, "hard_sphere"),
        Spacing::Free { hard_sphere: false } => (0.5, f64::INFINITY, "spacing_floor"),
        Spacing::Pinned(l) => (0.5 * l, 0.5 * l, "pinned_spacing"),
    }
}

/// The particle's surface up to height z_c, then the catenoid neck that leaves it
/// tangentially (neck radius r_c² at z = L/2): returns L/2 and r(z).
pub fn sphere_and_neck(zc: f64) -> (f64, impl Fn(f64) -> f64) {
    let rc = (1.0 - zc * zc).sqrt();
    let a = rc * rc;
    let half = zc + a * (zc / rc).asinh();
    let r = move |z: f64| {
        if z <= zc {
            (1.0 - z * z).max(0.0).sqrt()
        } else {
            a * ((z - half) / a).cosh()
        }
    };
    (half, r)
}

/// A start closing the period at L/2 = `half`: the tangent sphere-and-neck profile when one
/// reaches that far (L/2 up to ≈ 1.2), else the sphere up to z_c = 0.8 joined in value to
/// the catenoid with its neck at L/2 (a wider spacing than any tangent neck reaches).
pub fn start_profile(half: f64) -> Box<dyn Fn(f64) -> f64> {
    // Tangent family: L/2(z_c) rises to its maximum near z_c ≈ 0.82, then falls.
    let (mut lo, mut hi) = (0.0, 0.82);
    if sphere_and_neck(hi).0 >= half {
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if sphere_and_neck(mid).0 < half {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (_, r) = sphere_and_neck(0.5 * (lo + hi));
        return Box::new(r);
    }
    // Beyond: the sphere up to z_c = 0.8, then a cubic Hermite arc leaving it tangentially
    // and arriving flat at the neck (radius r_c/2) at L/2: smooth, if not a minimiser.
    let zc: f64 = 0.8;
    let rc = (1.0 - zc * zc).sqrt();
    let slope = -zc / rc;
    let neck = 0.5 * rc;
    let len = half - zc;
    Box::new(move |z: f64| {
        if z <= zc {
            (1.0 - z * z).max(0.0).sqrt()
        } else {
            let t = ((z - zc) / len).min(1.0);
            let (t2, t3) = (t * t, t * t * t);
            (2.0 * t3 - 3.0 * t2 + 1.0) * rc
                + (t3 - 2.0 * t2 + t) * len * slope
                + (-2.0 * t3 + 3.0 * t2) * neck
        }
    })
}

/// Which family of states a tube state belongs to (model.md, "Two tube branches").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Branch {
    /// Near L = 2R: particles in contact or nearly.
    Shallow,
    /// Deeply wrapped, L ≈ 2.3–2.4R.
    Deep,
}

/// A solved tube state.
pub struct TubeState {
    pub model: TubeModel,
    pub solution: Solution,
    pub branch: Branch,
    pub path: Vec<String>,
}

/// What a tube state shows.
#[derive(Clone, Debug, Serialize)]
pub struct TubeObservables {
    /// Energy per particle (one period).
    pub energy: f64,
    pub bending: f64,
    pub adhesion: f64,
    pub spacing: f64,
    pub neck_radius: f64,
    pub wrapped_fraction: f64,
    /// dE/dL where the spacing is held — the hard-sphere bound active (the contact force
    /// between neighbours) or a pinned L — else None.
    pub contact_force: Option<f64>,
    /// Three periods, (r, z) with the central particle at z = 0.
    pub profile: Vec<(f64, f64)>,
    /// One period, z ∈ [−L/2, L/2].
    pub densities: Vec<DensitySample>,
}

impl TubeState {
    pub fn converged(&self) -> bool {
        self.solution.converged()
    }

    pub fn spacing(&self) -> f64 {
        2.0 * self.solution.x[self.model.half_spacing]
    }

    /// Active limits that keep the state on the model's physical branch (neck floor, slope).
    pub fn wrapping_limits(&self) -> Vec<String> {
        self.solution
            .active
            .iter()
            .filter(|a| a.name.starts_with("r[") || a.name.starts_with("slope"))
            .map(|a| a.name.clone())
            .collect()
    }

    pub fn is_physical(&self) -> bool {
        self.converged() && self.wrapping_limits().is_empty()
    }

    pub fn observe(&self) -> TubeObservables {
        let x = &self.solution.x;
        let pc = &self.model.piece;
        let l = self.spacing();
        let (mut be, mut ad) = (0.0, 0.0);
        let mut half = Vec::new();
        let mut dens = Vec::new();
        for i in 0..=pc.n() {
            let p = pc.point(x, i);
            let (b, a) = self
                .model
                .energy
                .densities(p, pc.spacing_value(x), pc.centre_values(x));
            be += 2.0 * b * pc.weight(i);
            ad += 2.0 * a * pc.weight(i);
            half.push((p.r, p.z));
            dens.push(DensitySample {
                z: p.z,
                e_be: b / p.zs,
                e_ad: a / p.zs,
                e: (a + b) / p.zs,
            });
        }
        // One period by mirroring; three by translation.
        let mut period: Vec<(f64, f64)> = half.iter().rev().map(|&(r, z)| (r, -z)).collect();
        period.extend(half.iter().skip(1).copied());
        let mut profile = Vec::new();
        for k in [-1.0, 0.0, 1.0] {
            profile.extend(period.iter().map(|&(r, z)| (r, z + k * l)));
        }
        let mut densities: Vec<DensitySample> = dens
            .iter()
            .rev()
            .map(|d| DensitySample { z: -d.z, ..*d })
            .collect();
        densities.extend(dens.iter().skip(1).copied());
        // dE/dL where the spacing is held (hard-sphere bound active, or pinned): the bound
        // multiplier on L/2, halved.
        let held = self.solution.active.iter().any(|a| a.name == "hard_sphere")
            || matches!(self.model.spec.spacing, Spacing::Pinned(_));
        let contact_force =
            held.then(|| 0.5 * self.solution.bound_multipliers[self.model.half_spacing]);
        TubeObservables {
            energy: self.solution.objective,
            bending: be,
            adhesion: ad,
            spacing: l,
            neck_radius: half.last().map_or(f64::NAN, |p| p.0),
            wrapped_fraction: wrapped_fraction(&period, 0.0, self.model.spec.rho),
            contact_force,
            profile,
            densities,
        }
    }

    /// The half-period profile as a shape (for starts on other grids).
    pub fn shape(&self) -> Shape {
        let x = &self.solution.x;
        let pc = &self.model.piece;
        Shape::new(
            (0..=pc.n())
                .map(|i| pc.point(x, i))
                .map(|p| (p.r, p.z))
                .collect(),
        )
    }
}

fn branch_of(l: f64) -> Branch {
    if l < 2.15 {
        Branch::Shallow
    } else {
        Branch::Deep
    }
}

fn solve_on(
    model: TubeModel,
    settings: &Settings,
    x0: Vec<f64>,
    lambda: Option<&[f64]>,
    what: &str,
) -> TubeState {
    let solution = Sqp::new(settings.clone())
        .solve_warm(&model.nlp, &x0, lambda)
        .expect("TEMP");
    let l = 2.0 * solution.x[model.half_spacing];
    let path = vec![format!(
        "{what}: {} in {} iterations",
        solution.status, solution.iterations
    )];
    TubeState {
        model,
        solution,
        branch: branch_of(l),
        path,
    }
}

impl super::Candidate for TubeState {
    fn solution(&self) -> &Solution {
        &self.solution
    }
    fn is_physical(&self) -> bool {
        TubeState::is_physical(self)
    }
}

/// Where a tube solve starts.
pub enum TubeStart<'a> {
    /// From both kinds of state (touching and deeply wrapped), keeping the lower.
    Cold,
    /// From neighbouring states (one per branch, as a sweep keeps them), keeping the lower.
    From(&'a [&'a TubeState]),
}

/// Solve a tube state. A cold start tries a shallow start at L = 2R and a deep one at
/// L ≈ 2.35R (or the pinned L) and keeps the lower energy, so the report is the lower branch.
pub fn solve_tube(spec: &TubeSpec, settings: &Settings, start: TubeStart) -> TubeState {
    match start {
        TubeStart::Cold => {
            let halves: Vec<(f64, &str)> = match spec.spacing {
                Spacing::Pinned(l) => vec![(0.5 * l, "start at the pinned spacing")],
                Spacing::Free { .. } => vec![
                    (1.0, "shallow start, L = 2R"),
                    (1.175, "deep start, L = 2.35R"),
                ],
            };
            let mut best: Option<TubeState> = None;
            for (half, what) in halves {
                let model = TubeModel::build(spec);
                let x0 = model.initial(half, start_profile(half));
                let st = solve_on(model, settings, x0, None, what);
                best = Some(match best {
                    None => st,
                    Some(b) => better(b, st),
                });
            }
            let best = best.expect("at least one start");
            if best.is_physical() || spec.u == FALLBACK_U {
                return best;
            }
            // Neither start converged to a physical state: continue from u = 2 (both
            // branches meet the hard-sphere bound there) in steps of 0.1.
            let mut s = TubeSpec {
                u: FALLBACK_U,
                ..spec.clone()
            };
            let mut cur = solve_tube(&s, settings, TubeStart::Cold);
            let steps = ((spec.u - FALLBACK_U).abs() / 0.1).ceil().max(1.0) as usize;
            for k in 1..=steps {
                if !cur.converged() {
                    break;
                }
                s.u = if k == steps {
                    spec.u
                } else {
                    FALLBACK_U + (spec.u - FALLBACK_U) * k as f64 / steps as f64
                };
                // (Not TubeStart::From: its cold fallback would start this over.)
                match continue_from(&s, settings, &[&cur]) {
                    Some(next) => cur = next,
                    None => break,
                }
            }
            // A continuation that stopped short describes another u: no answer here.
            if cur.model.spec.u != spec.u {
                return best;
            }
            cur.path.insert(
                0,
                format!("continued from u = {FALLBACK_U} in {steps} steps"),
            );
            better(best, cur)
        }
        TubeStart::From(prevs) => match continue_from(spec, settings, prevs) {
            Some(b) if b.converged() => b,
            other => {
                let cold = solve_tube(spec, settings, TubeStart::Cold);
                match other {
                    Some(b) => better(b, cold),
                    None => cold,
                }
            }
        },
    }
}

/// The better of the warm solves from `prevs` (no cold fallback), None if there are none.
fn continue_from(spec: &TubeSpec, settings: &Settings, prevs: &[&TubeState]) -> Option<TubeState> {
    let mut best: Option<TubeState> = None;
    for prev in prevs {
        let same = prev.model.spec.points == spec.points;
        let st = if same {
            let mut x0 = prev.solution.x.clone();
            // Respect a changed pin or bound.
            let hl = prev.model.half_spacing;
            let (lo, hi, _) = half_spacing_bounds(spec.spacing);
            x0[hl] = x0[hl].clamp(lo, hi);
            solve_on(
                TubeModel::build(spec),
                settings,
                x0,
                Some(&prev.solution.multipliers),
                "continued",
            )
        } else {
            let sh = prev.shape();
            let half = prev.solution.x[prev.model.half_spacing];
            let m = TubeModel::build(spec);
            let x0 = m.initial(half, |z| sh.crossing(1, z, 0).map_or(1.0, |c| c.2));
            solve_on(m, settings, x0, None, "continued on a new grid")
        };
        best = Some(match best {
            None => st,
            Some(b) => better(b, st),
        });
    }
    best
}
