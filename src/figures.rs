//! The paper's figures: each runs the sweeps it needs (through [`crate::study`], so they
//! resume and record how they were obtained) and draws its panels under `results/<fig>/`.

use crate::config::{
    Config, GridConfig, GridKind, ModelConfig, OutputConfig, SceneConfig, SceneKind, Values,
};
use crate::error::Error;
use crate::output::plot::{Plot, Series};
use crate::output::{Csv, num, write_atomic};
use crate::physics::morse;
use crate::sqp::Settings;
use crate::study::{RunOptions, StateRecord, run};
use std::f64::consts::PI;
use std::path::Path;

/// Names of the figures `tubewrap figure` knows.
pub const FIGURES: [&str; 3] = ["fig2", "fig3", "fig4"];

/// Draw figure `name` into `out`.
pub fn figure(name: &str, out: &Path, progress: bool) -> Result<(), Error> {
    match name {
        "fig2" => fig2(out),
        "fig3" => fig3(out, progress),
        "fig4" => fig4(out, progress),
        other => Err(Error::Unavailable(format!(
            "no figure `{other}` (known: {})",
            FIGURES.join(", ")
        ))),
    }
}

fn plot_err(e: String) -> Error {
    Error::io("cannot draw a plot", std::io::Error::other(e))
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

fn by_rho(records: &[StateRecord], rho: f64) -> Vec<&StateRecord> {
    records
        .iter()
        .filter(|r| r.rho == rho && r.converged())
        .collect()
}

fn profile_series(r: &StateRecord, label: String) -> Series {
    Series::line(
        label,
        r.profile.iter().filter(|p| p.0 <= 2.0).copied().collect(),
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
        if let Some(r) = recs
            .iter()
            .find(|r| r.rho == 0.01 && (r.u - u).abs() < 1e-9 && r.converged())
        {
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
                rs.iter().map(|r| (r.u, r.wrapped_fraction)).collect(),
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
    Plot {
        title: "Fig. 3c: energy of a single particle".into(),
        x_label: "u".into(),
        y_label: "E_1p / κ".into(),
        series: es,
        ..Plot::default()
    }
    .write(&out.join("fig3c"))
    .map_err(plot_err)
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
        for r in recs.iter().filter(|r| r.converged()) {
            series.push(Series::line(
                format!("u = {}", r.u),
                r.densities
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
