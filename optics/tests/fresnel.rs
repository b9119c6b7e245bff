//! Fresnel equations against closed forms and an independent (real-valued,
//! Born & Wolf) computation.

use optics::fresnel::{absorptance_linear, absorptance_normal, absorptance_unpolarized, reflectances};
use optics::nalgebra::Complex;

/// Born & Wolf, Principles of Optics, §14.2 (real arithmetic only).
fn born_wolf(theta: f64, n: f64, k: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    let q = n * n - k * k - s * s;
    let root = (q * q + 4.0 * n * n * k * k).sqrt();
    let a = (0.5 * (root + q)).sqrt();
    let b = (0.5 * (root - q)).sqrt();
    let rs = ((a - c).powi(2) + b * b) / ((a + c).powi(2) + b * b);
    let st = s * s / c;
    let rp = rs * ((a - st).powi(2) + b * b) / ((a + st).powi(2) + b * b);
    (rs, rp)
}

const AL: Complex<f64> = Complex { re: 1.376, im: 10.24 };
const TI: Complex<f64> = Complex { re: 3.465, im: 4.008 };

#[test]
fn normal_incidence_matches_closed_form() {
    // Tolerance 1e-14: both are exact expressions.
    for nk in [AL, TI, Complex::new(1.5, 0.0), Complex::new(3.19, 11.24)] {
        let (n, k) = (nk.re, nk.im);
        let r0 = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        let (rs, rp) = reflectances(1.0, nk);
        assert!((rs - r0).abs() < 1e-14 && (rp - r0).abs() < 1e-14, "{nk}: {rs} {rp} vs {r0}");
        assert!((absorptance_normal(nk) - (1.0 - r0)).abs() < 1e-14);
    }
    // Reference values (optics.md): A0(Al, 1.064 µm) = 0.050, A0(Ti) = 0.385 to 3 digits.
    assert!((absorptance_normal(AL) - 0.050).abs() < 5e-4);
    assert!((absorptance_normal(TI) - 0.385).abs() < 5e-4);
}

#[test]
fn agrees_with_born_wolf_at_many_angles() {
    // Tolerance 1e-12 absolute on R (independent formulas, double precision).
    for nk in [AL, TI, Complex::new(3.19, 11.24), Complex::new(0.2, 3.0)] {
        for deg in [0.5, 10.0, 30.0, 45.0, 60.0, 75.0, 80.0, 85.0, 89.0, 89.9] {
            let th: f64 = f64::to_radians(deg);
            let (rs, rp) = reflectances(th.cos(), nk);
            let (bs, bp) = born_wolf(th, nk.re, nk.im);
            assert!((rs - bs).abs() < 1e-12, "R_s {nk} {deg}°: {rs} vs {bs}");
            assert!((rp - bp).abs() < 1e-12, "R_p {nk} {deg}°: {rp} vs {bp}");
            // R + A = 1 for both polarisations and their mean.
            let a = absorptance_unpolarized(th.cos(), nk);
            assert!((a + 0.5 * (rs + rp) - 1.0).abs() < 1e-15);
            assert!((absorptance_linear(th.cos(), nk, 0.0) - (1.0 - rp)).abs() < 1e-15);
            assert!((absorptance_linear(th.cos(), nk, std::f64::consts::FRAC_PI_2) - (1.0 - rs)).abs() < 1e-15);
        }
    }
}

#[test]
fn grazing_incidence_reflects_everything() {
    for nk in [AL, TI] {
        let (rs, rp) = reflectances(0.0, nk);
        assert!((rs - 1.0).abs() < 1e-14 && (rp - 1.0).abs() < 1e-14);
        let (rs, rp) = reflectances(1e-6, nk);
        assert!(rs > 0.9999 && rp > 0.9999, "{rs} {rp}");
    }
}

/// The pseudo-Brewster angle: maximum of A_p (minimum of R_p).
#[test]
fn p_minimum_at_pseudo_brewster_angle() {
    // Reference (optics.md): Al 84.4°, A_p,max 0.24; Ti 79.1°, 0.80. Tolerance 0.15° and 0.01.
    for (nk, deg_ref, amax_ref) in [(AL, 84.4, 0.24), (TI, 79.1, 0.80)] {
        let ap = |deg: f64| 1.0 - reflectances(deg.to_radians().cos(), nk).1;
        let (mut lo, mut hi) = (40.0f64, 89.99f64);
        for _ in 0..200 {
            let m1 = lo + (hi - lo) / 3.0;
            let m2 = hi - (hi - lo) / 3.0;
            if ap(m1) < ap(m2) { lo = m1 } else { hi = m2 }
        }
        let best = 0.5 * (lo + hi);
        assert!((best - deg_ref).abs() < 0.15, "{nk}: max at {best}°");
        assert!((ap(best) - amax_ref).abs() < 0.01, "{nk}: A_p,max = {}", ap(best));
        // R_s has no minimum: it rises monotonically.
        let rs = |deg: f64| reflectances(deg.to_radians().cos(), nk).0;
        assert!((1..89).all(|d| rs(d as f64 + 1.0) > rs(d as f64)));
    }
}
