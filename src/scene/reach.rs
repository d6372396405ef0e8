//! Which particles each node of a profile feels. A chain of n particles gave every node the
//! adhesion and a clearance row of all n, and a Hessian block over every spacing, though the
//! Morse potential is below 1e-9 u beyond [`RANGE_IN_RHO`]·ρ of a surface (model.md: "the
//! particles whose potential reaches the membrane"). The grid fitted to a state records, per
//! piece and particle, the nodes within that range (and a margin for what the solve moves);
//! a solution that needs a particle its model left out is re-solved with every particle.

use super::curve::Piece;
use super::tube::RANGE_IN_RHO;
use crate::physics::Particle;
use serde::{Deserialize, Serialize};

/// How far (R) a node may move relative to a particle between the state a grid is fitted to
/// and the solution on it before the model misses a particle in range: a quarter of the
/// hard-core diameter (no state of the chains figure moved farther; one that does is
/// re-solved with every particle, see [`Reach::covers`]).
pub const REACH_MARGIN: f64 = 0.5;

/// Per piece, per particle: the first and last node (inclusive) that feel the particle, or
/// `None` for none of them.
pub type NodeRanges = Vec<Vec<Option<(usize, usize)>>>;

/// The particles in the reach of each node, as the model includes them: the nodes within
/// the Morse range plus [`REACH_MARGIN`] at the state the grid was fitted to. Empty: every
/// node feels every particle.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Reach {
    /// The ranges per piece and particle.
    pub modelled: NodeRanges,
}

impl Reach {
    /// Every node feels every particle.
    pub fn is_all(&self) -> bool {
        self.modelled.is_empty()
    }

    /// The reach to model for the nodes of `pieces` at `x`, particles centred at `centres`.
    pub fn fitted(
        pieces: &[Piece],
        x: &[f64],
        centres: &[f64],
        particle: Particle,
        rho: f64,
    ) -> Self {
        let within = RANGE_IN_RHO * rho + REACH_MARGIN;
        Self {
            modelled: ranges(pieces, x, centres, particle, within),
        }
    }

    /// The nodes of `pieces` that particles centred at `centres` reach at `x` (no margin):
    /// what a solution needs its model to include.
    pub fn needed(
        pieces: &[Piece],
        x: &[f64],
        centres: &[f64],
        particle: Particle,
        rho: f64,
    ) -> NodeRanges {
        ranges(pieces, x, centres, particle, RANGE_IN_RHO * rho)
    }

    /// Whether a model built with this reach includes every node–particle pair of `needed`
    /// (ranges on the same pieces).
    pub fn covers(&self, needed: &NodeRanges) -> bool {
        if self.is_all() {
            return true;
        }
        let within = |need: &Option<(usize, usize)>, have: &Option<(usize, usize)>| match need {
            None => true,
            Some((a, b)) => have.is_some_and(|(lo, hi)| lo <= *a && *b <= hi),
        };
        self.modelled.len() == needed.len()
            && self.modelled.iter().zip(needed).all(|(have, need)| {
                have.len() == need.len() && need.iter().zip(have).all(|(n, h)| within(n, h))
            })
    }
}

/// Per piece and particle, the hull of the nodes within `within` of the particle's surface.
fn ranges(
    pieces: &[Piece],
    x: &[f64],
    centres: &[f64],
    particle: Particle,
    within: f64,
) -> NodeRanges {
    pieces
        .iter()
        .map(|pc| {
            let points: Vec<(f64, f64)> = (0..=pc.n()).map(|i| pc.position(x, i)).collect();
            let near = |c: f64| move |(r, z): (f64, f64)| particle.distance(r, z - c) < within;
            centres.iter().map(|&c| hull(&points, near(c))).collect()
        })
        .collect()
}

/// The first and last index whose point satisfies `near`.
fn hull(points: &[(f64, f64)], near: impl Fn((f64, f64)) -> bool) -> Option<(usize, usize)> {
    let first = points.iter().position(|&p| near(p))?;
    let last = points.iter().rposition(|&p| near(p))?;
    Some((first, last))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reach(modelled: Option<(usize, usize)>) -> Reach {
        Reach {
            modelled: vec![vec![modelled]],
        }
    }

    #[test]
    fn covers_what_the_modelled_ranges_contain() {
        let model = reach(Some((10, 20)));
        assert!(model.covers(&vec![vec![Some((10, 20))]]));
        assert!(model.covers(&vec![vec![None]]));
        assert!(!model.covers(&vec![vec![Some((9, 20))]]));
        assert!(!model.covers(&vec![vec![Some((10, 21))]]));
        assert!(!reach(None).covers(&vec![vec![Some((0, 0))]]));
        // Ranges of other pieces are not comparable; a model of every particle covers all.
        assert!(!model.covers(&vec![vec![None], vec![None]]));
        assert!(Reach::default().covers(&vec![vec![Some((0, 5))]]));
    }

    #[test]
    fn a_hull_spans_the_first_to_the_last_near_point() {
        let pts: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, 0.0)).collect();
        assert_eq!(hull(&pts, |(r, _)| (3.0..=6.0).contains(&r)), Some((3, 6)));
        assert_eq!(hull(&pts, |(r, _)| r > 20.0), None);
    }
}
