//! `tubewrap transitions`: the transitions of every ρ a config lists (the scene's options as
//! the config sets them), in parallel over ρ, as a table or JSON.

use crate::config::{Config, SceneKind};
use crate::scene::single::Single;
use crate::scene::transitions::{self, Bracket, Transitions};
use crate::scene::{Scene, SceneError, Spec};
use rayon::prelude::*;

/// The transitions of ρ under `cfg`: the single particle's, and the config's scene's if it
/// is a tube or chain.
fn of_rho(cfg: &Config, rho: f64) -> Result<Transitions, SceneError> {
    let points = cfg.grid.points;
    let single = Spec::with_options(rho, 0.0, points, Single::options(cfg));
    let (mut t, traces) = transitions::single(&single, &cfg.solver)?;
    if cfg.scene.kind != SceneKind::Single {
        crate::with_scene!(cfg.scene.kind, S => {
            let spec = Spec::with_options(rho, 0.0, points, S::options(cfg));
            transitions::scene::<S>(&mut t, &spec, (&traces.partial, &single), &cfg.solver)?;
        });
    }
    Ok(t)
}

/// The transitions of every ρ of `cfg` (each an error line where a branch could not start).
pub fn run(cfg: &Config) -> Vec<Result<Transitions, String>> {
    let rhos = cfg.model.rho.values();
    rhos.par_iter()
        .map(|&rho| of_rho(cfg, rho).map_err(|e| format!("ρ = {rho}: {e}")))
        .collect()
}

fn cell(b: Option<Bracket>) -> String {
    b.map_or_else(
        || "—".into(),
        |b| format!("{:.4} [{:.5}, {:.5}]", b.mid(), b.lo, b.hi),
    )
}

/// One line per ρ: each transition's midpoint and bracket.
pub fn table(ts: &[Transitions], kind: SceneKind) -> String {
    let mut s = String::from(
        "rho\tpoints\tu_half\tu_tight\tu_enveloped\tu_fold\tu_jump\tu_unwrap\tu_switch",
    );
    if kind != SceneKind::Single {
        s += &format!("\tu_fold_{kind}\tu_leaves_contact\tu_delta_E_zero");
    }
    s += "\n";
    for t in ts {
        let single = [
            t.u_half,
            t.u_tight,
            t.u_enveloped,
            t.u_fold,
            t.u_jump,
            t.u_unwrap,
            t.u_switch,
        ]
        .map(cell);
        s += &format!("{}\t{}\t{}", t.rho, t.points, single.join("\t"));
        if kind != SceneKind::Single {
            let (a, b, c) = (t.u_fold_scene, t.u_leaves_contact, t.u_delta_e_zero);
            s += &format!("\t{}\t{}\t{}", cell(a), cell(b), cell(c));
        }
        s += "\n";
    }
    s
}
