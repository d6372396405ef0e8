//! The keys a sweep can vary ([`Axis`]) and a sweep's split into branches: the product of
//! every axis but the one it continues along, each branch continued along that one (u, or
//! where u is fixed the one other key that varies).

use super::{Config, RepulsionValues, Values};
use serde::{Deserialize, Serialize};

/// A numeric key of the model a sweep can vary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// The range ρ/R of the adhesion potential.
    Rho,
    /// The number of particles of a chain.
    Particles,
    /// The membrane tension σ̃ = σR²/κ.
    Sigma,
    /// The spontaneous curvature m̃ = mR.
    SpontaneousCurvature,
    /// The particles' aspect α = a/b.
    Aspect,
    /// The bilayer thickness t/R.
    MembraneThickness,
    /// The repulsion's strength ε/κ.
    #[serde(rename = "repulsion.strength")]
    RepulsionStrength,
    /// The repulsion's range λ_D/R.
    #[serde(rename = "repulsion.range")]
    RepulsionRange,
    /// A pinned particle spacing L/R (tube, chain).
    PinSpacing,
    /// The adhesion strength u = UR²/κ.
    U,
}

impl Axis {
    /// Every axis, in the order a sweep's branches nest (outermost first; u last).
    pub const ALL: [Axis; 10] = [
        Axis::Rho,
        Axis::Particles,
        Axis::Sigma,
        Axis::SpontaneousCurvature,
        Axis::Aspect,
        Axis::MembraneThickness,
        Axis::RepulsionStrength,
        Axis::RepulsionRange,
        Axis::PinSpacing,
        Axis::U,
    ];

    /// Whether a state of scene `kind` has this key (the particles' count only a chain,
    /// spacings and their repulsion only the scenes with several particles).
    pub fn applies_to(self, kind: super::SceneKind) -> bool {
        use super::SceneKind::{Chain, Single};
        match self {
            Axis::Particles => kind == Chain,
            Axis::RepulsionStrength | Axis::RepulsionRange | Axis::PinSpacing => kind != Single,
            _ => true,
        }
    }

    /// Whether the tables of a config that does not set this key leave out its column
    /// (so that the tables written before the key existed stay as they were).
    pub fn column_only_when_set(self) -> bool {
        self == Axis::SpontaneousCurvature
    }

    /// The key as a sweep writes it (`sigma`, `repulsion.strength`).
    pub fn key(self) -> &'static str {
        match self {
            Axis::Rho => "rho",
            Axis::Particles => "particles",
            Axis::Sigma => "sigma",
            Axis::SpontaneousCurvature => "spontaneous_curvature",
            Axis::Aspect => "aspect",
            Axis::MembraneThickness => "membrane_thickness",
            Axis::RepulsionStrength => "repulsion.strength",
            Axis::RepulsionRange => "repulsion.range",
            Axis::PinSpacing => "pin_spacing",
            Axis::U => "u",
        }
    }

    /// Its column in the tables (`repulsion_strength`).
    pub fn column(self) -> &'static str {
        match self {
            Axis::RepulsionStrength => "repulsion_strength",
            Axis::RepulsionRange => "repulsion_range",
            other => other.key(),
        }
    }

    /// What it is, for the data dictionary.
    pub fn meaning(self) -> &'static str {
        match self {
            Axis::Rho => "range of the adhesion potential ρ/R",
            Axis::Particles => "number of particles of the chain",
            Axis::Sigma => "membrane tension σ̃ = σR²/κ",
            Axis::SpontaneousCurvature => {
                "spontaneous curvature m̃ = mR (> 0: the membrane curves around the particles)"
            }
            Axis::Aspect => "the particles' aspect α = a/b (prolate spheroids, long axis along z)",
            Axis::MembraneThickness => "bilayer thickness t/R (the floor of every neck)",
            Axis::RepulsionStrength => "strength ε/κ of the pair repulsion",
            Axis::RepulsionRange => "range λ_D/R of the pair repulsion",
            Axis::PinSpacing => "the pinned particle spacing L/R",
            Axis::U => "rescaled adhesion energy u = UR²/κ",
        }
    }

    /// Its axis label in rich text (the quantity in the model's units).
    pub fn label(self) -> &'static str {
        match self {
            Axis::Rho => "ρ/R",
            Axis::Particles => "particles n",
            Axis::Sigma => "σR^{2}/κ",
            Axis::SpontaneousCurvature => "mR",
            Axis::Aspect => "aspect α = a/b",
            Axis::MembraneThickness => "t/R",
            Axis::RepulsionStrength => "ε/κ",
            Axis::RepulsionRange => "λ_{D}/R",
            Axis::PinSpacing => "pinned spacing L/R",
            Axis::U => "u = UR^{2}/κ",
        }
    }

    /// A value of the key in physical units with the study's `[units]`: its axis label, the
    /// suffix of its column and the value. None for keys without dimension (α, n) and for σ
    /// where the units give no κ in J.
    pub fn physical(
        self,
        units: &super::Units,
        x: f64,
    ) -> Option<(&'static str, &'static str, f64)> {
        let nm = |label| Some((label, "nm", units.length_nm(x)));
        match self {
            Axis::Rho => nm("ρ (nm)"),
            Axis::MembraneThickness => nm("t (nm)"),
            Axis::RepulsionRange => nm("λ_{D} (nm)"),
            Axis::PinSpacing => nm("pinned spacing L (nm)"),
            Axis::Sigma => units.sigma_mn_per_m(x).map(|v| ("σ (mN/m)", "mN_per_m", v)),
            Axis::SpontaneousCurvature => Some(("m (1/nm)", "per_nm", units.curvature_per_nm(x))),
            Axis::RepulsionStrength => Some(("ε (k_{B}T)", "kT", units.energy_kt(x))),
            Axis::U => Some(("U (k_{B}T/nm^{2})", "kT_per_nm2", units.adhesion_kt_nm2(x))),
            Axis::Particles | Axis::Aspect => None,
        }
    }

    /// Its symbol in a curve's legend, in rich text (`σR^{2}/κ = 0.5`: the plots' fonts
    /// draw no combining tilde).
    pub fn symbol(self) -> &'static str {
        match self {
            Axis::Rho => "ρ",
            Axis::Particles => "n",
            Axis::Sigma => "σR^{2}/κ",
            Axis::SpontaneousCurvature => "mR",
            Axis::Aspect => "α",
            Axis::MembraneThickness => "t/R",
            Axis::RepulsionStrength => "ε/κ",
            Axis::RepulsionRange => "λ_{D}/R",
            Axis::PinSpacing => "L/R",
            Axis::U => "u",
        }
    }

    /// Whether a branch may continue its states along this axis: not along ρ (its grids
    /// differ too much) nor the number of particles (a chain of another length is another
    /// problem).
    pub fn continues(self) -> bool {
        !matches!(self, Axis::Rho | Axis::Particles)
    }

    /// The key's values in `cfg` (None where the config does not have the key: a repulsion
    /// or a particle count it does not set); a key left at its default has that one value.
    pub fn values(self, cfg: &Config) -> Option<Vec<f64>> {
        let m = &cfg.model;
        let or = |v: &Option<Values>, d: f64| v.as_ref().map_or(vec![d], Values::values);
        let rep = |f: fn(&RepulsionValues) -> &Values| m.repulsion.as_ref().map(|r| f(r).values());
        match self {
            Axis::Rho => Some(m.rho.values()),
            Axis::U => Some(m.u.values()),
            Axis::Sigma => Some(or(&m.sigma, 0.0)),
            Axis::SpontaneousCurvature => m.spontaneous_curvature.as_ref().map(Values::values),
            Axis::Aspect => Some(or(&m.aspect, 1.0)),
            Axis::MembraneThickness => {
                Some(or(&m.membrane_thickness, super::DEFAULT_MEMBRANE_THICKNESS))
            }
            Axis::RepulsionStrength => rep(|r| &r.strength),
            Axis::RepulsionRange => rep(|r| &r.range),
            Axis::Particles => cfg.scene.particles.as_ref().map(Values::values),
            Axis::PinSpacing => cfg.scene.pin_spacing.as_ref().map(Values::values),
        }
    }

    /// Set the key to the one value `v` (a repulsion, a particle count or a pinned spacing
    /// the config lacks stays absent: those keys need their other fields).
    pub fn set(self, cfg: &mut Config, v: f64) {
        let m = &mut cfg.model;
        let one = Values::One(v);
        match self {
            Axis::Rho => m.rho = one,
            Axis::U => m.u = one,
            Axis::Sigma => m.sigma = Some(one),
            Axis::SpontaneousCurvature => m.spontaneous_curvature = Some(one),
            Axis::Aspect => m.aspect = Some(one),
            Axis::MembraneThickness => m.membrane_thickness = Some(one),
            Axis::RepulsionStrength => {
                if let Some(r) = &mut m.repulsion {
                    r.strength = one;
                }
            }
            Axis::RepulsionRange => {
                if let Some(r) = &mut m.repulsion {
                    r.range = one;
                }
            }
            Axis::Particles => {
                if cfg.scene.particles.is_some() {
                    cfg.scene.particles = Some(one);
                }
            }
            Axis::PinSpacing => {
                if cfg.scene.pin_spacing.is_some() {
                    cfg.scene.pin_spacing = Some(one);
                }
            }
        }
    }
}

impl Config {
    /// The axes this sweep varies (more than one value), in [`Axis::ALL`]'s order.
    pub fn swept(&self) -> Vec<Axis> {
        let many = |a: &Axis| a.values(self).is_some_and(|v| v.len() > 1);
        Axis::ALL.into_iter().filter(many).collect()
    }

    /// The axes the states of this sweep are told apart by: ρ, u and every other key it
    /// varies.
    pub fn told_apart(&self) -> Vec<Axis> {
        let mut axes = vec![Axis::Rho, Axis::U];
        let others = self.swept().into_iter();
        axes.extend(others.filter(|a| !matches!(a, Axis::Rho | Axis::U)));
        axes
    }

    /// The axis each branch continues along: u, or where u is fixed the first other key that
    /// varies and can be continued in (u where none does: a branch of one state).
    pub fn continuation(&self) -> Axis {
        let swept = self.swept();
        match swept.contains(&Axis::U) {
            true => Axis::U,
            false => swept.into_iter().find(|a| a.continues()).unwrap_or(Axis::U),
        }
    }

    /// This config at each of its values of `axis`, in order (itself where it lacks the
    /// key).
    pub fn along(&self, axis: Axis) -> Vec<Config> {
        let Some(values) = axis.values(self) else {
            return vec![self.clone()];
        };
        let at = |v: f64| {
            let mut c = self.clone();
            axis.set(&mut c, v);
            c
        };
        values.into_iter().map(at).collect()
    }

    /// The branches of the sweep: one config per combination of the values of every axis
    /// but the continuation axis (outermost axis first), each holding the continuation
    /// axis's values.
    pub fn branches(&self) -> Vec<Config> {
        let along = self.continuation();
        let mut out = vec![self.clone()];
        for axis in Axis::ALL.into_iter().filter(|&a| a != along) {
            out = out.iter().flat_map(|c| c.along(axis)).collect();
        }
        out
    }

    /// The states of the sweep, each a config of one value per key, by branch and along
    /// each; the index of each state's branch beside it.
    pub fn points(&self) -> Vec<(usize, Config)> {
        let along = self.continuation();
        let branches = self.branches().into_iter().enumerate();
        let each = |(k, b): (usize, Config)| b.along(along).into_iter().map(move |p| (k, p));
        branches.flat_map(each).collect()
    }

    /// ρ and u of a point (their first values).
    pub fn rho_u(&self) -> (f64, f64) {
        (self.model.rho.first(), self.model.u.first())
    }

    /// The largest value of `axis` in the sweep (None where the config lacks the key).
    pub fn largest(&self, axis: Axis) -> Option<f64> {
        let values = axis.values(self)?;
        values.into_iter().reduce(f64::max)
    }

    /// The number of states of the sweep.
    pub fn count(&self) -> usize {
        Axis::ALL
            .iter()
            .filter_map(|a| a.values(self))
            .map(|v| v.len())
            .product()
    }
}

#[cfg(test)]
mod tests {
    use super::Axis;
    use crate::config::Units;

    /// Keys with a dimension convert as the tables' physical columns do; α and n have none,
    /// and σ needs κ in J.
    #[test]
    fn keys_convert_to_physical_units() {
        let units = Units {
            radius_nm: 10.0,
            kappa_kT: Some(20.0),
            kappa_J: None,
            temperature_K: None,
        };
        assert_eq!(Axis::Rho.physical(&units, 0.1), Some(("ρ (nm)", "nm", 1.0)));
        // u = UR²/κ: u = 2.5 is U = 2.5 · 20 k_BT / (10 nm)² = 0.5 k_BT/nm².
        let (_, unit, v) = Axis::U.physical(&units, 2.5).unwrap();
        assert_eq!(unit, "kT_per_nm2");
        assert!((v - 0.5).abs() < 1e-15);
        assert_eq!(Axis::Sigma.physical(&units, 0.5), None);
        assert_eq!(Axis::Aspect.physical(&units, 2.0), None);
        let warm = Units {
            temperature_K: Some(300.0),
            ..units.clone()
        };
        let (label, _, v) = Axis::Sigma.physical(&warm, 0.5).unwrap();
        let expected = 0.5 * 20.0 * crate::config::BOLTZMANN * 300.0 / 1e-16 * 1e3;
        assert_eq!(label, "σ (mN/m)");
        assert!((v - expected).abs() < 1e-12 * expected);
    }
}
