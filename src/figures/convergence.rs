//! `convergence`: what a user trades for speed. For each reference case (single particle and
//! tube at ρ = 0.1 and 0.01, the two-particle chain at ρ = 0.1, all at u = 3): E against the
//! number of points (125 … 8000) on uniform and, for the single particle, graded grids; E
//! against the solver tolerance; the time of each cold solve; the Richardson-extrapolated E∞
//! with its error estimate and observed order; plots of error against N and against time.

use super::{draw, plot_err};
use crate::error::Error;
use crate::output::plot::{Plot, Series};
use crate::output::{Csv, num, write_atomic};
use crate::scene::chain::{Chain, ChainSpec};
use crate::scene::single::{Single, SingleSpec};
use crate::scene::tube::{Tube, TubeSpec};
use crate::scene::{Scene, SceneError, Spec, State, cold};
use crate::sqp::Settings;
use crate::study::richardson;
use std::path::Path;
use std::time::Instant;

/// A reference case.
#[derive(Clone, Copy, Debug)]
pub enum Case {
    Single { rho: f64, graded: bool },
    Tube { rho: f64 },
    Chain { rho: f64 },
}

impl Case {
    pub fn name(&self) -> String {
        match *self {
            Case::Single { rho, graded } => {
                format!(
                    "single ρ={rho} {}",
                    if graded { "graded" } else { "uniform" }
                )
            }
            Case::Tube { rho } => format!("tube ρ={rho}"),
            Case::Chain { rho } => format!("chain n=2 ρ={rho}"),
        }
    }

    /// Fewest points the scene accepts.
    fn min_points(&self) -> usize {
        match self {
            Case::Chain { .. } => 250,
            _ => 125,
        }
    }

    /// One cold solve at u = 3: (status, E, wall time, SQP iterations of the last solve).
    pub fn solve(&self, points: usize, settings: &Settings) -> (String, f64, f64, usize) {
        let t = Instant::now();
        // (physical, solution), or why there is no state.
        fn run<S: Scene>(
            spec: &Spec<S::Options>,
            settings: &Settings,
        ) -> Result<(bool, crate::sqp::Solution), SceneError> {
            cold::<S>(spec, settings).map(|s: State<S>| (s.is_physical(), s.solution))
        }
        let res = match *self {
            Case::Single { rho, graded } => {
                let mut spec = SingleSpec::new(rho, 3.0, points);
                spec.options.graded = graded;
                run::<Single>(&spec, settings)
            }
            Case::Tube { rho } => run::<Tube>(&TubeSpec::new(rho, 3.0, points), settings),
            Case::Chain { rho } => run::<Chain>(&ChainSpec::new(rho, 3.0, 2, points), settings),
        };
        let time = t.elapsed().as_secs_f64();
        match res {
            Ok((true, s)) => ("converged".into(), s.objective, time, s.iterations),
            Ok((false, s)) => (
                format!("{} (not physical)", s.status),
                f64::NAN,
                time,
                s.iterations,
            ),
            Err(_) => ("failed".into(), f64::NAN, time, 0),
        }
    }
}

/// The cases of the study.
pub fn cases() -> Vec<Case> {
    vec![
        Case::Single {
            rho: 0.1,
            graded: false,
        },
        Case::Single {
            rho: 0.1,
            graded: true,
        },
        Case::Single {
            rho: 0.01,
            graded: false,
        },
        Case::Single {
            rho: 0.01,
            graded: true,
        },
        Case::Tube { rho: 0.1 },
        Case::Tube { rho: 0.01 },
        Case::Chain { rho: 0.1 },
    ]
}

/// Grid sizes (doubling, so successive differences give the observed order).
pub const POINTS: [usize; 7] = [125, 250, 500, 1000, 2000, 4000, 8000];
/// Solver tolerances, at 1000 points.
pub const TOLERANCES: [f64; 6] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10];

/// E∞ by Richardson extrapolation at order 2 from the two finest grids, Roache's GCI
/// (safety 1.25) as its error bar, and the observed order from the three finest.
pub fn extrapolate(e: &[(usize, f64)]) -> Option<(f64, f64, f64)> {
    let fin: Vec<&(usize, f64)> = e.iter().filter(|p| p.1.is_finite()).collect();
    let n = fin.len();
    if n < 3 {
        return None;
    }
    let (e1, e2, e3) = (fin[n - 3].1, fin[n - 2].1, fin[n - 1].1);
    let order = ((e1 - e2) / (e2 - e3)).abs().log2();
    let (e_inf, bar) = richardson(fin[n - 1].0, e3, fin[n - 2].0, e2);
    Some((e_inf, bar, order))
}

pub fn convergence(out: &Path, progress: bool) -> Result<(), Error> {
    let settings = Settings::default();
    let mut csv = Csv::new(&[
        "case",
        "points",
        "status",
        "energy",
        "error_vs_extrapolated",
        "time_s",
        "iterations",
    ]);
    let mut tol_csv = Csv::new(&[
        "case",
        "points",
        "tolerance",
        "status",
        "energy",
        "difference_to_tol_1e-10",
        "time_s",
        "iterations",
    ]);
    let mut err_n = Vec::new();
    let mut err_t = Vec::new();
    let mut tol_series = Vec::new();
    let mut limits = Vec::new();
    for (k, case) in cases().into_iter().enumerate() {
        let mut rows = Vec::new();
        for &n in POINTS.iter().filter(|&&n| n >= case.min_points()) {
            let r = case.solve(n, &settings);
            if progress {
                eprintln!(
                    "{}: N = {n}: {} E = {:.7} in {:.3} s",
                    case.name(),
                    r.0,
                    r.1,
                    r.2
                );
            }
            rows.push((n, r));
        }
        let es: Vec<(usize, f64)> = rows.iter().map(|(n, r)| (*n, r.1)).collect();
        let ext = extrapolate(&es);
        let e_inf = ext.map_or(f64::NAN, |x| x.0);
        let mut pn = Vec::new();
        let mut pt = Vec::new();
        for (n, (status, e, t, it)) in &rows {
            let err = (e - e_inf).abs();
            csv.row(&[
                case.name(),
                n.to_string(),
                status.clone(),
                num(Some(*e)),
                num(Some(err)),
                format!("{t:.4}"),
                it.to_string(),
            ]);
            // The finest grid's error against E∞ is a fraction of its own error bar: left
            // out of the log plots.
            if err.is_finite() && err > 0.0 && *n < *POINTS.last().unwrap() {
                pn.push(((*n as f64).log10(), err.log10()));
                pt.push((t.log10(), err.log10()));
            }
        }
        err_n.push(Series {
            color: Some(k),
            ..Series::line(case.name(), pn.clone())
        });
        err_n.push(Series {
            color: Some(k),
            ..Series::markers("", pn)
        });
        err_t.push(Series {
            color: Some(k),
            ..Series::line(case.name(), pt.clone())
        });
        err_t.push(Series {
            color: Some(k),
            ..Series::markers("", pt)
        });
        // Tolerance, at 1000 points.
        let mut tol_rows = Vec::new();
        for &tol in &TOLERANCES {
            let s = Settings {
                tol,
                ..Settings::default()
            };
            tol_rows.push((tol, case.solve(1000, &s)));
        }
        let reference = tol_rows.last().map_or(f64::NAN, |r| r.1.1);
        let mut pts = Vec::new();
        for (tol, (status, e, t, it)) in &tol_rows {
            let d = (e - reference).abs();
            tol_csv.row(&[
                case.name(),
                "1000".into(),
                format!("{tol:e}"),
                status.clone(),
                num(Some(*e)),
                num(Some(d)),
                format!("{t:.4}"),
                it.to_string(),
            ]);
            if d > 0.0 && d.is_finite() {
                pts.push((tol.log10(), d.log10()));
            }
        }
        tol_series.push(Series {
            color: Some(k),
            ..Series::line(case.name(), pts)
        });
        let row = |n: usize| rows.iter().find(|r| r.0 == n).map(|r| r.1.clone());
        limits.push(serde_json::json!({
            "case": case.name(),
            "extrapolated_energy": ext.map(|x| x.0),
            "error_bar": ext.map(|x| x.1),
            "observed_order": ext.map(|x| x.2),
            "from_points": POINTS[POINTS.len() - 3..].to_vec(),
            "at_1000_points": row(1000).map(|r| serde_json::json!({
                "energy": r.1, "error": (r.1 - e_inf).abs(), "time_s": r.2,
            })),
        }));
    }
    let w = |csv: &Csv, name: &str| {
        let p = out.join(name);
        csv.write(&p)
            .map_err(|e| Error::io(format!("cannot write {}", p.display()), e))
    };
    w(&csv, "convergence.csv")?;
    w(&tol_csv, "tolerance.csv")?;
    let summary = serde_json::json!({
        "tubewrap_version": env!("CARGO_PKG_VERSION"),
        "figure": "convergence",
        "what": "cold solves at u = 3 against the number of points and the solver tolerance; \
                 E∞ by Richardson extrapolation (order 2) from the two finest grids, error bar \
                 from Roache's GCI (safety 1.25), observed order from the three finest",
        "points": POINTS,
        "tolerances": TOLERANCES,
        "solver": settings,
        "threads": 1,
        "cases": limits,
    });
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(|e| Error::io("cannot write convergence", e))?;
    Plot {
        title: "Discretisation error against points (u = 3)".into(),
        x_label: "log10 N".into(),
        y_label: "log10 |E(N) − E∞|".into(),
        series: {
            let mut s = err_n;
            // Slope −2: second order.
            s.push(Series::dashed("", vec![(2.0, -1.0), (3.5, -4.0)]));
            s
        },
        ..Plot::default()
    }
    .write(&out.join("error_vs_points"))
    .map_err(plot_err)?;
    draw(
        out,
        "error_vs_time",
        "Error against time of a cold solve (u = 3)",
        "log10 time (s)",
        "log10 |E(N) − E∞|",
        err_t,
    )?;
    draw(
        out,
        "tolerance",
        "Solver tolerance at 1000 points",
        "log10 tol",
        "log10 |E(tol) − E(1e-10)|",
        tol_series,
    )
}
