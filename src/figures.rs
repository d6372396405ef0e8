//! The paper's figures: each runs the sweeps it needs (through [`crate::study`], so they
//! resume and record how they were obtained) and draws its panels under `results/<fig>/`.

use crate::config::{
    Config, GridConfig, GridKind, ModelConfig, OutputConfig, SceneConfig, SceneKind, Values,
};
use crate::error::Error;
use crate::observe::Observed;
use crate::output::plot::{Plot, Series};
use crate::output::{Csv, num, write_atomic};
use crate::physics::morse;
use crate::scene::tube::Branch;
use crate::sqp::Settings;
use crate::study::{RunOptions, StateRecord};
use std::f64::consts::PI;
use std::path::Path;

pub mod chains;
pub mod convergence;

/// Names of the figures `tubewrap figure` knows.
pub const FIGURES: [&str; 9] = [
    "fig1",
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "fig6",
    "fig7",
    "chains",
    "constraints",
];

/// Draw figure `name` into `out`.
pub fn figure(name: &str, out: &Path, progress: bool) -> Result<(), Error> {
    match name {
        "fig1" => chains::fig1(out, progress),
        "fig2" => fig2(out),
        "fig3" => fig3(out, progress),
        "fig4" => fig4(out, progress),
        "fig5" => fig5(out, progress),
        "fig6" => fig6(out, progress),
        "fig7" => chains::fig7(out, progress),
        "chains" => chains::chains(out, progress),
        "constraints" => constraints(out),
        "convergence" => convergence::convergence(out, progress),
        other => Err(Error::Unavailable(format!(
            "no figure `{other}` (known: {}, convergence)",
            FIGURES.join(", ")
        ))),
    }
}

/// A plain line plot `<out>/<name>.{svg,png}`.
fn draw(
    out: &Path,
    name: &str,
    title: impl Into<String>,
    x_label: &str,
    y_label: impl Into<String>,
    series: Vec<Series>,
) -> Result<(), Error> {
    Plot {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
        ..Plot::default()
    }
    .write(&out.join(name))
    .map_err(plot_err)
}

fn scene_err(e: crate::scene::SceneError) -> Error {
    Error::Unavailable(e.to_string())
}

fn plot_err(e: crate::output::PlotError) -> Error {
    Error::io("cannot draw a plot", std::io::Error::other(e))
}

/// A tube sweep config (L free, hard-sphere bound).
pub fn tube_sweep(rho: Vec<f64>, u: Values, points: usize) -> Config {
    let mut c = single_sweep(rho, u, points);
    c.scene.kind = SceneKind::Tube;
    c
}

/// A single-particle sweep config.
pub fn single_sweep(rho: Vec<f64>, u: Values, points: usize) -> Config {
    Config {
        scene: SceneConfig {
            kind: SceneKind::Single,
            particles: None,
            pin_spacing: None,
            hard_sphere: true,
            outer_radius: None,
            neck_min: None,
        },
        model: ModelConfig {
            rho: Values::List(rho),
            u,
        },
        grid: GridConfig {
            points,
            kind: GridKind::Uniform,
        },
        solver: Settings::default(),
        output: OutputConfig::default(),
        units: None,
    }
}

/// Fig. 2: the Morse potential V(d)/U against d/ρ.
fn fig2(out: &Path) -> Result<(), Error> {
    let pts: Vec<(f64, f64)> = (0..=600)
        .map(|i| {
            let x = -0.5 + 5.5 * i as f64 / 600.0;
            (x, morse(x, 1.0, 1.0))
        })
        .collect();
    let mut csv = Csv::new(&["d_over_rho", "V_over_U"]);
    for &(x, v) in &pts {
        csv.row(&[num(Some(x)), num(Some(v))]);
    }
    csv.write(&out.join("potential.csv"))
        .map_err(|e| Error::io("cannot write fig2", e))?;
    let summary = serde_json::json!({
        "tubewrap_version": env!("CARGO_PKG_VERSION"),
        "figure": "fig2",
        "what": "Morse potential V(d)/U = exp(-2d/rho) - 2 exp(-d/rho) against d/rho (analytic)",
        "minimum": {"d_over_rho": 0.0, "V_over_U": -1.0},
    });
    write_atomic(&out.join("summary.json"), summary.to_string().as_bytes())
        .map_err(|e| Error::io("cannot write fig2", e))?;
    Plot {
        title: "Fig. 2: adhesion potential".into(),
        x_label: "d/ρ".into(),
        y_label: "V(d)/U".into(),
        series: vec![
            Series::line("V/U", pts),
            Series::dashed("", vec![(-0.5, 0.0), (5.0, 0.0)]),
        ],
        y_range: Some((-1.1, 1.5)),
        ..Plot::default()
    }
    .write(&out.join("fig2"))
    .map_err(plot_err)
}

/// A record of a physical solution, with its numbers at hand (the record's other fields
/// through `Deref`).
#[derive(Clone, Copy)]
pub(crate) struct Solved<'a> {
    rec: &'a StateRecord,
    pub energy: f64,
    pub observed: &'a Observed,
}

impl<'a> Solved<'a> {
    pub fn of(rec: &'a StateRecord) -> Option<Self> {
        let v = rec.values.as_ref().filter(|_| rec.converged())?;
        Some(Self {
            rec,
            energy: v.energy,
            observed: &v.observed,
        })
    }
}

impl std::ops::Deref for Solved<'_> {
    type Target = StateRecord;
    fn deref(&self) -> &StateRecord {
        self.rec
    }
}

/// Run a sweep of a figure; its records.
pub(crate) fn run(cfg: &Config, opts: &RunOptions) -> Result<Vec<StateRecord>, Error> {
    Ok(crate::study::run(cfg, opts)?.records)
}

fn by_rho(records: &[StateRecord], rho: f64) -> Vec<Solved<'_>> {
    records
        .iter()
        .filter(|r| r.rho == rho)
        .filter_map(Solved::of)
        .collect()
}

fn profile_series(r: Solved, label: String) -> Series {
    Series::line(
        label,
        r.observed
            .profile
            .iter()
            .filter(|p| p.0 <= 2.0)
            .copied()
            .collect(),
    )
}

/// Fig. 3: (a) profiles at ρ = 0.01 for u = 1 … 4, (b) wrapped fraction against u,
/// (c) E_1p against u with the ρ → 0 limit.
fn fig3(out: &Path, progress: bool) -> Result<(), Error> {
    let us = Values::Range {
        from: 0.5,
        to: 6.0,
        step: 0.25,
    };
    let cfg = single_sweep(vec![0.01, 0.03, 0.1, 0.2], us, 1000);
    let recs = run(
        &cfg,
        &RunOptions {
            out: out.to_path_buf(),
            progress,
        },
    )?;
    // (a)
    let mut series = Vec::new();
    for u in [1.0, 2.0, 2.2, 2.5, 3.0, 4.0] {
        if let Some(r) = find(&recs, 0.01, u) {
            series.push(profile_series(r, format!("u = {u}")));
        }
    }
    Plot {
        title: "Fig. 3a: profiles, ρ = 0.01R".into(),
        x_label: "r/R".into(),
        y_label: "z/R".into(),
        series,
        circles: vec![(0.0, 1.0, 1.0)],
        equal_aspect: true,
        x_range: Some((0.0, 2.0)),
        y_range: Some((-0.1, 3.0)),
    }
    .write(&out.join("fig3a"))
    .map_err(plot_err)?;
    // (b), (c)
    let mut xs = Vec::new();
    let mut es = Vec::new();
    for rho in [0.01, 0.03, 0.1, 0.2] {
        let rs = by_rho(&recs, rho);
        if rho != 0.2 {
            xs.push(Series::line(
                format!("ρ = {rho}"),
                rs.iter()
                    .map(|r| (r.u, r.observed.wrapped_fraction))
                    .collect(),
            ));
        }
        es.push(Series::line(
            format!("ρ = {rho}"),
            rs.iter().map(|r| (r.u, r.energy)).collect(),
        ));
    }
    Plot {
        title: "Fig. 3b: wrapped fraction".into(),
        x_label: "u".into(),
        y_label: "wrapped fraction x".into(),
        series: xs,
        y_range: Some((0.0, 1.05)),
        ..Plot::default()
    }
    .write(&out.join("fig3b"))
    .map_err(plot_err)?;
    es.push(Series::dashed(
        "ρ → 0",
        vec![(0.5, 0.0), (2.0, 0.0), (6.0, 4.0 * PI * (2.0 - 6.0))],
    ));
    draw(
        out,
        "fig3c",
        "Fig. 3c: energy of a single particle",
        "u",
        "E_1p / κ",
        es,
    )
}

/// Fig. 4: energy densities e_be, e_ad, e along z at ρ = 0.01 for u = 2.0, 2.2, 2.8.
fn fig4(out: &Path, progress: bool) -> Result<(), Error> {
    let cfg = single_sweep(vec![0.01], Values::List(vec![2.0, 2.2, 2.8]), 1000);
    let recs = run(
        &cfg,
        &RunOptions {
            out: out.to_path_buf(),
            progress,
        },
    )?;
    type Panel = (
        &'static str,
        &'static str,
        fn(&crate::observe::DensitySample) -> f64,
    );
    let panels: [Panel; 3] = [
        ("fig4a", "e_be", |d| d.e_be),
        ("fig4b", "e_ad", |d| d.e_ad),
        ("fig4c", "e", |d| d.e),
    ];
    for (name, label, f) in panels {
        let mut series = Vec::new();
        for r in recs.iter().filter_map(Solved::of) {
            series.push(Series::line(
                format!("u = {}", r.u),
                r.observed
                    .densities
                    .iter()
                    .filter(|d| d.z <= 2.3)
                    .map(|d| (d.z, f(d)))
                    .collect(),
            ));
        }
        let bound = match label {
            "e_be" => Some(4.0 * PI),
            _ => None,
        };
        if let Some(b) = bound {
            series.push(Series::dashed("4π/R (bound)", vec![(0.0, b), (2.3, b)]));
        }
        Plot {
            title: format!("Fig. 4: {label}(z), ρ = 0.01R"),
            x_label: "z/R".into(),
            y_label: format!("{label} · R/κ"),
            series,
            x_range: Some((0.0, 2.3)),
            ..Plot::default()
        }
        .write(&out.join(name))
        .map_err(plot_err)?;
    }
    Ok(())
}

/// The ρ values of the tube figures.
const TUBE_RHOS: [f64; 4] = [0.01, 0.03, 0.1, 0.2];

fn find(recs: &[StateRecord], rho: f64, u: f64) -> Option<Solved<'_>> {
    recs.iter()
        .filter(|r| r.rho == rho && (r.u - u).abs() < 1e-9)
        .find_map(Solved::of)
}

/// Fig. 5: (a) three central particles of the tube at ρ = 0.01 for u = 2, 2.4, 3; (b) the
/// optimal spacing L against u; (c) ΔE = E_tube − E_1p against u (the same grids).
fn fig5(out: &Path, progress: bool) -> Result<(), Error> {
    let us = Values::Range {
        from: 1.0,
        to: 4.0,
        step: 0.2,
    };
    let tube = run(
        &tube_sweep(TUBE_RHOS.to_vec(), us.clone(), 1000),
        &RunOptions {
            out: out.join("tube"),
            progress,
        },
    )?;
    let single = run(
        &single_sweep(TUBE_RHOS.to_vec(), us, 1000),
        &RunOptions {
            out: out.join("single"),
            progress,
        },
    )?;
    let mut csv = Csv::new(&[
        "rho",
        "u",
        "E_tube",
        "E_1p",
        "delta_E",
        "L",
        "branch",
        "hard_sphere_active",
    ]);
    let mut ls = Vec::new();
    let mut des = Vec::new();
    for rho in TUBE_RHOS {
        let mut lp = Vec::new();
        let mut dp = Vec::new();
        for t in by_rho(&tube, rho) {
            let Some(s) = find(&single, rho, t.u) else {
                continue;
            };
            let de = t.energy - s.energy;
            csv.row(&[
                rho.to_string(),
                t.u.to_string(),
                num(Some(t.energy)),
                num(Some(s.energy)),
                num(Some(de)),
                num(t.observed.spacing),
                t.observed.branch.map_or("", Branch::name).to_string(),
                t.observed.contact_force.is_some().to_string(),
            ]);
            lp.push((t.u, t.observed.spacing.unwrap_or(f64::NAN)));
            dp.push((t.u, de));
        }
        ls.push(Series::line(format!("ρ = {rho}"), lp));
        des.push(Series::line(format!("ρ = {rho}"), dp));
    }
    csv.write(&out.join("delta_e.csv"))
        .map_err(|e| Error::io("cannot write fig5", e))?;
    // (a): three periods, one above the other.
    let mut series = Vec::new();
    let mut circles = Vec::new();
    for (k, u) in [2.0, 2.4, 3.0].into_iter().enumerate() {
        let Some(t) = find(&tube, 0.01, u) else {
            continue;
        };
        let off = 3.0 * k as f64;
        let l = t.observed.spacing.unwrap_or(2.0);
        let upper: Vec<(f64, f64)> = t
            .observed
            .profile
            .iter()
            .map(|&(r, z)| (z, off + r))
            .collect();
        let lower: Vec<(f64, f64)> = t
            .observed
            .profile
            .iter()
            .map(|&(r, z)| (z, off - r))
            .collect();
        series.push(Series {
            color: Some(k),
            ..Series::line(format!("u = {u}, L = {l:.3}R"), upper)
        });
        series.push(Series {
            color: Some(k),
            ..Series::line("", lower)
        });
        for j in [-1.0, 0.0, 1.0] {
            circles.push((j * l, off, 1.0));
        }
    }
    Plot {
        title: "Fig. 5a: three central particles of a tube, ρ = 0.01R".into(),
        x_label: "z/R".into(),
        y_label: "r/R (offset by 3 per u)".into(),
        series,
        circles,
        equal_aspect: true,
        ..Plot::default()
    }
    .write(&out.join("fig5a"))
    .map_err(plot_err)?;
    draw(out, "fig5b", "Fig. 5b: optimal spacing", "u", "L/R", ls)?;
    des.push(Series::dashed("", vec![(1.0, 0.0), (4.0, 0.0)]));
    draw(
        out,
        "fig5c",
        "Fig. 5c: energy gain of cooperative wrapping",
        "u",
        "ΔE = E_tube − E_1p (κ)",
        des,
    )
}

/// Fig. 6: energy densities of one period: (a) ρ = 0.01, u = 2, 2.4, 3; (b) u = 2, all ρ.
fn fig6(out: &Path, progress: bool) -> Result<(), Error> {
    let a = run(
        &tube_sweep(vec![0.01], Values::List(vec![2.0, 2.4, 3.0]), 1000),
        &RunOptions {
            out: out.join("a"),
            progress,
        },
    )?;
    let b = run(
        &tube_sweep(TUBE_RHOS.to_vec(), Values::List(vec![2.0]), 1000),
        &RunOptions {
            out: out.join("b"),
            progress,
        },
    )?;
    let curves = |recs: &[StateRecord], label: &dyn Fn(&StateRecord) -> String| -> Vec<Series> {
        recs.iter()
            .filter_map(Solved::of)
            .map(|r| {
                Series::line(
                    label(&r),
                    r.observed.densities.iter().map(|d| (d.z, d.e)).collect(),
                )
            })
            .collect()
    };
    draw(
        out,
        "fig6a",
        "Fig. 6a: e(z) over one period, ρ = 0.01R",
        "z/R",
        "e · R/κ",
        curves(&a, &|r| format!("u = {}", r.u)),
    )?;
    draw(
        out,
        "fig6b",
        "Fig. 6b: e(z) over one period, u = 2",
        "z/R",
        "e · R/κ",
        curves(&b, &|r| format!("ρ = {}", r.rho)),
    )
}

/// Constraint-active against inactive optima: E and L with L free (L ≥ 2R), pinned at 2R,
/// and without the hard-sphere bound, at ρ = 0.01 and 0.1 for u = 2, 2.4, 3, with the
/// multipliers; and the membrane-mediated interaction E_tube(L) at u = 3 for L = 2R … 4R.
fn constraints(out: &Path) -> Result<(), Error> {
    use crate::scene::spacing::Spacing;
    use crate::scene::tube::{Tube, TubeSpec, TubeState};
    use crate::scene::{Scene, cold, from_neighbour};
    let s = Settings::default();
    let mut csv = Csv::new(&[
        "rho",
        "u",
        "case",
        "status",
        "E",
        "L",
        "dE_dL_at_held_L",
        "active",
    ]);
    let mut json = Vec::new();
    for rho in [0.01, 0.1] {
        for u in [2.0, 2.4, 3.0] {
            for (case, spacing) in [
                ("L free, L >= 2R", Spacing::Free { hard_sphere: true }),
                ("L pinned at 2R", Spacing::Pinned(2.0)),
                ("no hard-sphere bound", Spacing::Free { hard_sphere: false }),
            ] {
                let mut spec = TubeSpec::new(rho, u, 1000);
                spec.options.spacing = spacing;
                let st = cold::<Tube>(&spec, &s).map_err(scene_err)?;
                let o = Tube::observe(&st);
                let energy = st.solution.objective;
                // (Multipliers of spacing bounds per unit L: dE/dL.)
                let active: Vec<String> = crate::study::Active::of(&st)
                    .iter()
                    .map(|a| format!("{} ({:.4})", a.name, a.multiplier))
                    .collect();
                csv.row(&[
                    rho.to_string(),
                    u.to_string(),
                    case.into(),
                    st.solution.status.to_string(),
                    num(Some(energy)),
                    num(o.spacing),
                    num(o.contact_force),
                    active.join(" "),
                ]);
                json.push(serde_json::json!({
                    "rho": rho, "u": u, "case": case, "status": st.solution.status,
                    "energy": energy, "spacing": o.spacing, "dE_dL": o.contact_force,
                    "active": active, "iterations": st.solution.iterations,
                }));
            }
        }
    }
    csv.write(&out.join("constraints.csv"))
        .map_err(|e| Error::io("cannot write constraints", e))?;
    // E_tube(L) at u = 3.
    let mut series = Vec::new();
    let mut el = Csv::new(&["rho", "u", "L", "E", "dE_dL"]);
    for rho in [0.01, 0.1] {
        let mut pts = Vec::new();
        let mut prev: Option<TubeState> = None;
        for k in 0..=20 {
            let l = 2.0 + 0.1 * k as f64;
            let mut spec = TubeSpec::new(rho, 3.0, 1000);
            spec.options.spacing = Spacing::Pinned(l);
            let st = match &prev {
                Some(p) => from_neighbour(&spec, &s, p),
                None => cold::<Tube>(&spec, &s),
            }
            .map_err(scene_err)?;
            if st.converged() {
                let o = Tube::observe(&st);
                let energy = st.solution.objective;
                el.row(&[
                    rho.to_string(),
                    "3".into(),
                    num(Some(l)),
                    num(Some(energy)),
                    num(o.contact_force),
                ]);
                pts.push((l, energy));
                prev = Some(st);
            }
        }
        series.push(Series::markers(format!("ρ = {rho}"), pts));
    }
    el.write(&out.join("interaction.csv"))
        .map_err(|e| Error::io("cannot write constraints", e))?;
    let summary = serde_json::json!({
        "tubewrap_version": env!("CARGO_PKG_VERSION"),
        "what": "tube optima with L free (L >= 2R), pinned at 2R, and without the hard-sphere bound; E_tube(L) at u = 3",
        "points": 1000, "tolerance": s.tol, "states": json,
    });
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(|e| Error::io("cannot write constraints", e))?;
    draw(
        out,
        "interaction",
        "Membrane-mediated interaction in a tube, u = 3",
        "L/R (pinned)",
        "E_tube per particle (κ)",
        series,
    )
}
