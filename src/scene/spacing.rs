//! How the spacings L of the particles in a tube or chain are held: free with the
//! hard-sphere bound L ≥ 2R, free down to L = R without it, or pinned.

use super::roles::Role;
use crate::config::Config;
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

impl Spacing {
    /// Whether particles enclosed in shells of radius `shell` fit: a pinned spacing below
    /// the shells' diameter would make them overlap.
    pub fn fits_shells(self, shell: f64) -> bool {
        match self {
            Spacing::Free { .. } => true,
            Spacing::Pinned(l) => l >= 2.0 * shell,
        }
    }

    /// The condition in words, for tables: `L ≥ 2R`, `L ≥ R`, `L = 2.2R`.
    pub fn condition(self) -> String {
        let times_r = |v: f64| {
            if v == 1.0 {
                "R".to_string()
            } else {
                format!("{v}R")
            }
        };
        match self {
            Spacing::Free { hard_sphere: true } => format!("L ≥ {}", times_r(CONTACT)),
            Spacing::Free { hard_sphere: false } => format!("L ≥ {}", times_r(FLOOR)),
            Spacing::Pinned(l) => format!("L = {}", times_r(l)),
        }
    }
}

/// The spacing of touching hard spheres, L = 2R.
pub const CONTACT: f64 = 2.0;
/// The smallest spacing without the hard-sphere bound, L = R: centres stay apart.
pub const FLOOR: f64 = 1.0;
/// The spacing of the deeply wrapped start (model.md, "two tube branches": L ≈ 2.3–2.4R).
pub const DEEP_START: f64 = 2.35;

impl Spacing {
    /// How a config holds the spacings: pinned, or free with or without the hard-sphere
    /// bound.
    pub fn of(cfg: &Config) -> Self {
        match cfg.scene.pin_spacing {
            Some(l) => Spacing::Pinned(l),
            None => Spacing::Free {
                hard_sphere: cfg.scene.hard_sphere,
            },
        }
    }

    /// Bounds on L, the role of a bound and the name it is reported under.
    pub fn bounds(&self) -> (f64, f64, Role, &'static str) {
        match *self {
            Spacing::Free { hard_sphere: true } => {
                (CONTACT, f64::INFINITY, Role::HardSphere, "hard_sphere")
            }
            Spacing::Free { hard_sphere: false } => {
                (FLOOR, f64::INFINITY, Role::SpacingFloor, "spacing_floor")
            }
            Spacing::Pinned(l) => (l, l, Role::PinnedSpacing, "pinned_spacing"),
        }
    }

    /// The smallest L the spacing can take.
    pub fn shortest(&self) -> f64 {
        self.bounds().0
    }

    /// The spacings cold starts try, with what they are: touching particles and deeply
    /// wrapped ones (the two branches), or the pinned spacing.
    pub fn starts(&self) -> Vec<(f64, &'static str)> {
        match *self {
            Spacing::Pinned(l) => vec![(l, "start at the pinned spacing")],
            Spacing::Free { .. } => vec![
                (CONTACT, "shallow start, L = 2R"),
                (DEEP_START, "deep start, L = 2.35R"),
            ],
        }
    }
}
