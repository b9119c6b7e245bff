//! Special functions for the analytic solutions.

/// Complementary error function, |relative error| < 1.2e-7 (Chebyshev fit,
/// Press et al., Numerical Recipes `erfcc`).
///
/// ```
/// assert!((sph_core::validation::erfc(0.5) - 0.4795001221869535).abs() < 1e-7);
/// ```
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let ans = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 { ans } else { 2.0 - ans }
}

/// Error function erf(x) = 1 − erfc(x).
pub fn erf(x: f64) -> f64 {
    1.0 - erfc(x)
}

/// Root λ of λ e^(λ²) erf(λ) = St/√π (one-phase Stefan problem), by bisection.
///
/// ```
/// // Tabulated values: St = 0.1, 0.5, 1, 2 → λ = 0.220016, 0.464786, 0.620063, 0.800601.
/// for (st, l) in [(0.1, 0.220016), (0.5, 0.464786), (1.0, 0.620063), (2.0, 0.800601)] {
///     assert!((sph_core::validation::stefan_lambda(st) - l).abs() < 2e-6);
/// }
/// ```
pub fn stefan_lambda(stefan_number: f64) -> f64 {
    let target = stefan_number / std::f64::consts::PI.sqrt();
    let f = |l: f64| l * (l * l).exp() * erf(l) - target;
    let (mut a, mut b) = (0.0, 5.0);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(m) > 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}
