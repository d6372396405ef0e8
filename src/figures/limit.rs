//! The contact limit ρ → 0 of a transition from its values at three ρ in a geometric
//! sequence: u(ρ) ≈ u₀ + c ρ^p with the order p fitted to the three (Aitken's Δ²), so that
//! lines that approach their limit like √ρ and like ρ are both extrapolated; beside it the
//! first-order (p = 1) Richardson value, whose distance from u₀ says how far to trust it.

/// An extrapolated limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// u₀ with the fitted order.
    pub value: f64,
    /// The fitted order p.
    pub order: f64,
    /// u₀ from the two smallest ρ assuming p = 1.
    pub first_order: f64,
}

/// The limit of `u` at ρ → 0 from `(ρ, u)` at three ρ in decreasing order and one ratio;
/// why not, where the three do not approach a limit monotonically (the differences change
/// sign or grow).
pub fn extrapolate(at: [(f64, f64); 3]) -> Result<Limit, &'static str> {
    let [(r1, u1), (r2, u2), (_, u3)] = at;
    let (d1, d2) = (u1 - u2, u2 - u3);
    if d1 == 0.0 || d2 == 0.0 || d1.signum() != d2.signum() {
        return Err("the three values do not move one way as ρ falls");
    }
    let ratio = d1 / d2;
    if ratio <= 1.0 {
        return Err("the steps between the three values do not shrink as ρ falls");
    }
    let q = r1 / r2;
    Ok(Limit {
        value: u3 - d2 / (ratio - 1.0),
        order: ratio.ln() / q.ln(),
        first_order: u3 - d2 / (q - 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_law_approach_is_extrapolated_exactly() {
        for p in [0.5, 1.0, 2.0] {
            let u = |r: f64| 3.0 + 2.0 * r.powf(p);
            let l = extrapolate([0.01, 0.005, 0.0025].map(|r| (r, u(r)))).unwrap();
            assert!((l.value - 3.0).abs() < 1e-12, "p = {p}: {l:?}");
            assert!((l.order - p).abs() < 1e-9, "p = {p}: {l:?}");
        }
        let l = extrapolate([0.01, 0.005, 0.0025].map(|r| (r, 1.0 + r))).unwrap();
        assert!((l.first_order - 1.0).abs() < 1e-12);
    }

    #[test]
    fn values_that_do_not_settle_have_no_limit() {
        assert!(extrapolate([(0.01, 1.83), (0.005, 1.68), (0.0025, 2.39)]).is_err());
        assert!(extrapolate([(0.01, 1.0), (0.005, 1.1), (0.0025, 1.3)]).is_err());
    }
}
