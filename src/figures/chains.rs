//! The chain figures: Fig. 7 (two-particle tubes), `chains` (n = 2 … 6, beyond the paper)
//! and Fig. 1 (the three minimum-energy states as 3D surfaces, with mesh files).

use super::{Solved, draw, find, plot_err, run, single_sweep, tube_sweep};
use crate::config::{Config, SceneKind, Values};
use crate::error::Error;
use crate::output::plot::{Plot, Series};
use crate::output::view3d::{Body, Scene3d, write_views};
use crate::output::{Csv, num, write_atomic};
use crate::study::RunOptions;
use crate::surface::{PolyMesh, is_closed, resample, revolve, sphere, write_obj};
use std::f64::consts::PI;
use std::path::Path;

/// A chain sweep config: n particles, L_k free with the hard-sphere bound.
pub fn chain_sweep(n: usize, rho: Vec<f64>, u: Values, points: usize) -> Config {
    let mut c = single_sweep(rho, u, points);
    c.scene.kind = SceneKind::Chain;
    c.scene.particles = Some(n);
    c
}

/// The best energy a record offers: extrapolated when it has an error estimate.
fn best_energy(r: Solved) -> f64 {
    r.error.as_ref().map_or(r.energy, |e| e.extrapolated)
}

fn error_bar(r: Solved) -> Option<f64> {
    r.error.as_ref().map(|e| e.error_bar)
}

fn with_estimate(mut c: Config) -> Config {
    c.output.error_estimate = true;
    c
}

fn opts(out: &Path, sub: &str, progress: bool) -> RunOptions {
    RunOptions {
        out: out.join(sub),
        progress,
    }
}

/// Points of a chain of n particles in the chain figures (the single particle's 1000 points
/// over a belt about n times as long, less the shared pole and flare).
fn chain_points(n: usize) -> usize {
    750 * n
}

/// A profile panel of a chain: the profile (r, z) and its mirror image, with the particles.
fn chain_profile(
    r: Solved,
    offset: f64,
    color: usize,
    label: String,
) -> (Vec<Series>, Vec<(f64, f64, f64)>) {
    let right: Vec<(f64, f64)> = r
        .observed
        .profile
        .iter()
        .map(|&(x, z)| (offset + x, z))
        .collect();
    let left: Vec<(f64, f64)> = r
        .observed
        .profile
        .iter()
        .map(|&(x, z)| (offset - x, z))
        .collect();
    let series = vec![
        Series {
            color: Some(color),
            ..Series::line(label, right)
        },
        Series {
            color: Some(color),
            ..Series::line("", left)
        },
    ];
    let circles = r
        .observed
        .chain
        .as_ref()
        .map(|c| c.centres.iter().map(|&z| (offset, z, 1.0)).collect())
        .unwrap_or_default();
    (series, circles)
}

/// Fig. 7: (a) two-particle tubes at ρ = 0.1 for u = 2 and 4; (b) E_2p − E_1p − E_tube
/// against u at ρ = 0.1, each energy extrapolated from its grid and the half grid.
pub fn fig7(out: &Path, progress: bool) -> Result<(), Error> {
    let us = Values::Range {
        from: 2.0,
        to: 6.0,
        step: 0.25,
    };
    let rho = vec![0.1];
    let chain = run(
        &with_estimate(chain_sweep(2, rho.clone(), us.clone(), 1500)),
        &opts(out, "chain", progress),
    )?;
    let single = run(
        &with_estimate(single_sweep(rho.clone(), us.clone(), 1000)),
        &opts(out, "single", progress),
    )?;
    let tube = run(
        &with_estimate(tube_sweep(rho, us, 1000)),
        &opts(out, "tube", progress),
    )?;
    let mut csv = Csv::new(&[
        "u",
        "E_2p",
        "E_2p_error_bar",
        "E_1p",
        "E_tube",
        "E_2p_minus_E_1p_minus_E_tube",
        "error_bar",
        "L",
        "hard_sphere_active",
        "dE_dL",
    ]);
    let mut diff = Vec::new();
    for c in chain.iter().filter_map(Solved::of) {
        let (Some(s), Some(t)) = (find(&single, 0.1, c.u), find(&tube, 0.1, c.u)) else {
            continue;
        };
        let d = best_energy(c) - best_energy(s) - best_energy(t);
        let bar = [c, s, t].into_iter().filter_map(error_bar).sum::<f64>();
        let ch = c.observed.chain.as_ref();
        let force = ch.and_then(|c| c.contact_forces.first().copied().flatten());
        csv.row(&[
            c.u.to_string(),
            num(Some(best_energy(c))),
            num(error_bar(c)),
            num(Some(best_energy(s))),
            num(Some(best_energy(t))),
            num(Some(d)),
            num(Some(bar)),
            num(ch.and_then(|c| c.spacings.first().copied())),
            force.is_some().to_string(),
            num(force),
        ]);
        diff.push((c.u, d));
    }
    csv.write(&out.join("two_particles.csv"))
        .map_err(|e| Error::io("cannot write fig7", e))?;
    let mut series = Vec::new();
    let mut circles = Vec::new();
    for (k, u) in [2.0, 4.0].into_iter().enumerate() {
        let Some(r) = find(&chain, 0.1, u) else {
            continue;
        };
        let l = r
            .observed
            .chain
            .as_ref()
            .and_then(|c| c.spacings.first().copied());
        let label = format!("u = {u}, L = {:.3}R", l.unwrap_or(f64::NAN));
        let (s, c) = chain_profile(r, 4.0 * k as f64, k, label);
        series.extend(s);
        circles.extend(c);
    }
    Plot {
        title: "Fig. 7a: two-particle tubes, ρ = 0.1R".into(),
        x_label: "r/R (u = 2 left, u = 4 right)".into(),
        y_label: "z/R".into(),
        series,
        circles,
        equal_aspect: true,
        ..Plot::default()
    }
    .write(&out.join("fig7a"))
    .map_err(plot_err)?;
    draw(
        out,
        "fig7b",
        "Fig. 7b: E_2p − E_1p − E_tube, ρ = 0.1R",
        "u",
        "E_2p − E_1p − E_tube (κ)",
        vec![
            Series::line("extrapolated in N", diff.clone()),
            Series::markers("", diff),
            Series::dashed("", vec![(2.0, 0.0), (6.0, 0.0)]),
        ],
    )
}

/// The n of the `chains` study.
pub const CHAIN_NS: [usize; 5] = [2, 3, 4, 5, 6];
/// Its adhesion energies.
pub const CHAIN_US: [f64; 2] = [3.0, 4.0];

/// `chains`: E_np for n = 2 … 6 at ρ = 0.1, u = 3 and 4, against E_1p + (n − 1) E_tube,
/// and the spacings along each chain.
pub fn chains(out: &Path, progress: bool) -> Result<(), Error> {
    let us = Values::List(CHAIN_US.to_vec());
    let rho = vec![0.1];
    let single = run(
        &with_estimate(single_sweep(rho.clone(), us.clone(), 1000)),
        &opts(out, "single", progress),
    )?;
    let tube = run(
        &with_estimate(tube_sweep(rho.clone(), us.clone(), 1000)),
        &opts(out, "tube", progress),
    )?;
    let mut runs = Vec::new();
    for n in CHAIN_NS {
        let recs = run(
            &with_estimate(chain_sweep(n, rho.clone(), us.clone(), chain_points(n))),
            &opts(out, &format!("n{n}"), progress),
        )?;
        runs.push((n, recs));
    }
    let mut csv = Csv::new(&[
        "n",
        "u",
        "points",
        "E_np",
        "E_np_error_bar",
        "E_np_per_particle",
        "E_1p_plus_n_minus_1_E_tube",
        "E_np_minus_E_(n-1)p",
        "E_tube",
        "spacings",
        "held",
    ]);
    let mut per_particle: Vec<Series> = Vec::new();
    let mut spacing_series: Vec<Series> = Vec::new();
    let mut increments: Vec<Series> = Vec::new();
    for (ku, &u) in CHAIN_US.iter().enumerate() {
        let (Some(s), Some(t)) = (find(&single, 0.1, u), find(&tube, 0.1, u)) else {
            continue;
        };
        let (e1, et) = (best_energy(s), best_energy(t));
        let mut pts = vec![(1.0, e1)];
        let mut est = vec![(1.0, e1)];
        let mut inc = Vec::new();
        let mut prev = Some(e1);
        for (n, recs) in &runs {
            let Some(r) = find(recs, 0.1, u) else {
                prev = None;
                continue;
            };
            let c = r.observed.chain.as_ref();
            let e = best_energy(r);
            let nf = *n as f64;
            let estimate = e1 + (nf - 1.0) * et;
            let step = prev.map(|p| e - p);
            if let Some(d) = step {
                inc.push((nf, d));
            }
            prev = Some(e);
            let spacings = c.map(|c| c.spacings.clone()).unwrap_or_default();
            let held = c
                .map(|c| {
                    c.contact_forces
                        .iter()
                        .map(|f| f.is_some().to_string())
                        .collect::<Vec<_>>()
                        .join(" ")
                })
                .unwrap_or_default();
            csv.row(&[
                n.to_string(),
                u.to_string(),
                r.points.to_string(),
                num(Some(e)),
                num(error_bar(r)),
                num(Some(e / nf)),
                num(Some(estimate)),
                num(step),
                num(Some(et)),
                spacings
                    .iter()
                    .map(|l| num(Some(*l)))
                    .collect::<Vec<_>>()
                    .join(" "),
                held,
            ]);
            pts.push((nf, e / nf));
            est.push((nf, estimate / nf));
            spacing_series.push(Series {
                color: Some(ku * 5 + n - 2),
                ..Series::line(
                    format!("u = {u}, n = {n}"),
                    spacings
                        .iter()
                        .enumerate()
                        .map(|(k, &l)| ((k + 1) as f64, l))
                        .collect(),
                )
            });
        }
        per_particle.push(Series {
            color: Some(ku),
            ..Series::line(format!("E_np/n, u = {u}"), pts.clone())
        });
        per_particle.push(Series {
            color: Some(ku),
            ..Series::markers("", pts)
        });
        per_particle.push(Series {
            color: Some(ku + 2),
            ..Series::line(format!("(E_1p + (n−1) E_tube)/n, u = {u}"), est)
        });
        per_particle.push(Series::dashed("", vec![(1.0, et), (6.0, et)]));
        increments.push(Series {
            color: Some(ku),
            ..Series::line(format!("E_np − E_(n−1)p − E_tube, u = {u}"), {
                inc.iter().map(|&(n, d)| (n, d - et)).collect()
            })
        });
    }
    csv.write(&out.join("chains.csv"))
        .map_err(|e| Error::io("cannot write chains", e))?;
    draw(
        out,
        "chains_energy",
        "Chains, ρ = 0.1R: energy per particle (dashed: E_tube)",
        "n",
        "E/n (κ)",
        per_particle,
    )?;
    draw(
        out,
        "chains_increment",
        "Chains: adding a particle costs E_tube",
        "n",
        "E_np − E_(n−1)p − E_tube (κ)",
        increments,
    )?;
    draw(
        out,
        "chains_spacings",
        "Chains: spacings L_k along the chain",
        "k",
        "L_k/R",
        spacing_series,
    )
}

/// Azimuthal steps and profile points of the exported meshes.
pub const MESH_SEGMENTS: usize = 48;
pub const MESH_PROFILE_POINTS: usize = 240;
pub const MESH_SPHERE_RINGS: usize = 24;

/// The membrane (full turn) and particles of a state as meshes (z: the paper's coordinates).
pub fn state_meshes(profile: &[(f64, f64)], centres: &[f64]) -> Vec<PolyMesh> {
    let mut m = vec![revolve(
        "membrane",
        &resample(profile, MESH_PROFILE_POINTS),
        MESH_SEGMENTS,
        (0.0, 2.0 * PI),
    )];
    for (k, &c) in centres.iter().enumerate() {
        m.push(sphere(
            &format!("particle_{}", k + 1),
            c,
            1.0,
            MESH_SPHERE_RINGS,
            MESH_SEGMENTS,
        ));
    }
    m
}

/// The 3D view of a state: the membrane's far half, the particles inside.
/// z is turned over so the tube rises from the flat membrane towards the top of the page.
fn view(title: &str, caption: String, profile: &[(f64, f64)], centres: &[f64]) -> Scene3d {
    let azimuth: f64 = -0.35;
    let flip: Vec<(f64, f64)> = resample(profile, 110)
        .iter()
        .map(|&(r, z)| (r, -z))
        .collect();
    // Cut away the half that faces the camera (its edges then lie on the silhouette).
    let gap = PI;
    let membrane = revolve(
        "membrane",
        &flip,
        36,
        (azimuth + 0.5 * gap, azimuth + 2.0 * PI - 0.5 * gap),
    );
    let mut bodies = vec![Body {
        mesh: membrane,
        color: (110, 160, 215),
        two_sided: true,
    }];
    for &c in centres {
        bodies.push(Body {
            mesh: sphere("particle", -c, 1.0, 16, 32),
            color: (235, 175, 60),
            two_sided: false,
        });
    }
    Scene3d {
        title: title.into(),
        caption,
        bodies,
        azimuth,
        elevation: 0.45,
    }
}

/// Fig. 1: the minimum-energy states at ρ = 0.1, u = 3 — one particle, the two-particle
/// tube, three central particles of a long tube — as shaded 3D views and OBJ meshes.
pub fn fig1(out: &Path, progress: bool) -> Result<(), Error> {
    let rho = vec![0.1];
    let u = Values::List(vec![3.0]);
    let single = run(
        &with_estimate(single_sweep(rho.clone(), u.clone(), 1000)),
        &opts(out, "single", progress),
    )?;
    let two = run(
        &with_estimate(chain_sweep(2, rho.clone(), u.clone(), 1500)),
        &opts(out, "two_particles", progress),
    )?;
    let tube = run(
        &with_estimate(tube_sweep(rho, u, 1000)),
        &opts(out, "tube", progress),
    )?;
    let missing =
        |what: &str| Error::Unavailable(format!("fig1: the {what} state did not converge"));
    let s = find(&single, 0.1, 3.0).ok_or_else(|| missing("single-particle"))?;
    let c = find(&two, 0.1, 3.0).ok_or_else(|| missing("two-particle"))?;
    let t = find(&tube, 0.1, 3.0).ok_or_else(|| missing("tube"))?;
    let two_centres = c
        .observed
        .chain
        .as_ref()
        .map(|c| c.centres.clone())
        .unwrap_or_default();
    let l = t.observed.spacing.unwrap_or(2.0);
    let tube_centres = [-l, 0.0, l];
    let states: [(&str, Solved, Vec<f64>, f64); 3] = [
        ("single", s, vec![1.0], best_energy(s)),
        ("two_particles", c, two_centres, best_energy(c) / 2.0),
        ("tube", t, tube_centres.to_vec(), best_energy(t)),
    ];
    let mut meshes_summary = Vec::new();
    let mut prof = Csv::new(&["state", "r", "z"]);
    for (name, r, centres, _) in &states {
        let meshes = state_meshes(&r.observed.profile, centres);
        let path = out.join(format!("{name}.obj"));
        let comment = format!(
            "tubewrap {} fig1: {name}, rho = 0.1, u = 3 (R = 1); axis of revolution z\n\
             objects: membrane (surface of revolution), particle_k (spheres)",
            env!("CARGO_PKG_VERSION")
        );
        write_obj(&path, &meshes, &comment)
            .map_err(|e| Error::io(format!("cannot write {}", path.display()), e))?;
        meshes_summary.push(serde_json::json!({
            "state": name,
            "file": format!("{name}.obj"),
            "objects": meshes.iter().map(|m| serde_json::json!({
                "name": m.name,
                "vertices": m.vertices.len(),
                "faces": m.faces.len(),
                "closed": is_closed(m.vertices.len(), &m.faces),
            })).collect::<Vec<_>>(),
        }));
        for &(x, z) in &r.observed.profile {
            prof.row(&[name.to_string(), num(Some(x)), num(Some(z))]);
        }
    }
    prof.write(&out.join("profiles.csv"))
        .map_err(|e| Error::io("cannot write fig1", e))?;
    let panels = [
        view(
            "(a) single particle",
            format!("E = {:.3} κ", states[0].3),
            &s.observed.profile,
            &states[0].2,
        ),
        view(
            "(b) two-particle tube",
            format!("E = {:.3} κ per particle", states[1].3),
            &c.observed.profile,
            &states[1].2,
        ),
        view(
            "(c) three central particles of a long tube",
            format!("E = {:.3} κ per particle", states[2].3),
            &t.observed.profile,
            &states[2].2,
        ),
    ];
    write_views(&out.join("fig1"), &panels, (560, 640)).map_err(plot_err)?;
    let summary = serde_json::json!({
        "tubewrap_version": env!("CARGO_PKG_VERSION"),
        "figure": "fig1",
        "what": "minimum-energy states at rho = 0.1, u = 3: energies (extrapolated from the grid \
                 and its half grid) per particle, meshes",
        "energies_per_particle": {
            "single": states[0].3,
            "two_particles": states[1].3,
            "tube": states[2].3,
        },
        "error_bars": {
            "single": error_bar(s),
            "two_particles": error_bar(c).map(|e| e / 2.0),
            "tube": error_bar(t),
        },
        "paper": {"single": -15.85, "two_particles": null, "tube": -18.53},
        "converged_reference": {"single": -15.764, "tube": -18.530},
        "points": {"single": s.points, "two_particles": c.points, "tube": t.points},
        "meshes": meshes_summary,
    });
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(|e| Error::io("cannot write fig1", e))
}
