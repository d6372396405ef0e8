//! The Morse adhesion potential.

use crate::scalar::Scalar;

/// V(d)/κ = u (e^(−2d/ρ) − 2 e^(−d/ρ)): minimum −u at d = 0, decaying on the scale ρ.
#[inline]
pub fn morse<D: Scalar>(d: D, u: f64, rho: f64) -> D {
    let e = (-d / rho).exp();
    (e * e - e * 2.0) * u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_depth_and_position() {
        assert!((morse(0.0f64, 3.0, 0.1) + 3.0).abs() < 1e-15);
        // V'(0) = 0 and V grows on both sides.
        assert!(morse(1e-3f64, 3.0, 0.1) > -3.0 && morse(-1e-3f64, 3.0, 0.1) > -3.0);
        // The tail is 2e^(−d/ρ) − e^(−2d/ρ): below 1e-9 u from d ≈ 21.4ρ on (model.md: "about
        // 20ρ").
        let d = 21.0f64 * 0.1;
        let tail = 2.0 * (-21.0f64).exp() - (-42.0f64).exp();
        assert!((morse(d, 1.0, 0.1) + tail).abs() < 1e-15 * tail);
        assert!(morse(22.0f64 * 0.1, 1.0, 0.1).abs() < 1e-9);
    }
}
