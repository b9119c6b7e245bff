//! The 3-D Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012), support radius 2h:
//! W(r, h) = 21/(16π h³) (1 − q/2)⁴ (2q + 1), q = r/h ≤ 2.

/// Normalisation 21/(16π) of the 3-D Wendland C2 kernel with support 2h.
const ALPHA_3D: f64 = 21.0 / (16.0 * std::f64::consts::PI);

/// W(r, h) in 1/m³ (used by the tests; the criteria need only ∇W).
#[cfg(test)]
pub(crate) fn w(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q >= 2.0 {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    ALPHA_3D / (h * h * h) * t * t * t * t * (2.0 * q + 1.0)
}

/// dW/dr divided by r (so that ∇ᵢWᵢⱼ = `dw_over_r(r, h)` · xᵢⱼ), in 1/m⁵.
#[inline]
pub(crate) fn dw_over_r(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q >= 2.0 {
        return 0.0;
    }
    let t = 1.0 - 0.5 * q;
    // dW/dq = α/h³ · (−5 q t³); dW/dr = dW/dq / h; divided by r = q h.
    -5.0 * ALPHA_3D / (h * h * h * h * h) * t * t * t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalised_and_consistent() {
        // ∫ W dV = 4π ∫ W r² dr = 1 (midpoint rule, 1e-6 relative).
        let h = 0.7;
        let n = 20000;
        let dr = 2.0 * h / n as f64;
        let integral: f64 = (0..n).map(|k| (k as f64 + 0.5) * dr).map(|r| 4.0 * std::f64::consts::PI * r * r * w(r, h) * dr).sum();
        assert!((integral - 1.0).abs() < 1e-6, "{integral}");
        // Derivative against central differences.
        for r in [0.1, 0.5, 1.0, 1.3] {
            let fd = (w(r + 1e-6, h) - w(r - 1e-6, h)) / 2e-6;
            assert!((fd - dw_over_r(r, h) * r).abs() < 1e-6 * fd.abs().max(1.0), "r = {r}");
        }
        assert_eq!(w(1.4, h), 0.0);
    }
}
