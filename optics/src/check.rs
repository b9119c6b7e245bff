//! Plugin checks: run your own [`PhaseFunction`] or [`ReflectionModel`]
//! through these in your tests (every built-in passes them in ours).
//!
//! * [`phase_function`]: pdf finite and ≥ 0; 2π ∫ p dμ = 1 (to 1e-3, composite
//!   Simpson); the declared mean cosine equals the integral of μ p (to 1e-3);
//!   the sampled mean cosine agrees with it within 4 standard errors; the
//!   histogram of sampled μ agrees with the pdf (χ² below dof + 4√(2 dof)).
//! * [`reflection_model`]: for several angles of incidence and normals,
//!   every outgoing direction is a unit vector strictly above the surface
//!   (no penetration); ∫ pdf dω + delta fraction = 1 (to 1e-3: the model
//!   neither creates nor loses power); the share of mirror reflections agrees
//!   with the delta fraction within 4σ; sampled cos θ_out agrees with the pdf (χ²).

use std::f64::consts::TAU;

use nalgebra::{Unit, Vector3};

use crate::phase::PhaseFunction;
use crate::reflection::{ReflectionModel, mirror};
use crate::rng::{direction_about, ray_rng};

/// A failed check, saying which property and by how much.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plugin check `{property}` failed: {message}")]
pub struct CheckError {
    /// Which property failed.
    pub property: &'static str,
    /// Details with the numbers.
    pub message: String,
}

fn fail<T>(property: &'static str, message: String) -> Result<T, CheckError> {
    Err(CheckError { property, message })
}

/// Numbers measured by [`phase_function`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseReport {
    /// 2π ∫ p dμ.
    pub normalisation: f64,
    /// 2π ∫ μ p dμ.
    pub mean_cosine_integral: f64,
    /// Mean of the sampled μ.
    pub mean_cosine_sampled: f64,
    /// Standard error of that mean.
    pub mean_cosine_std_error: f64,
    /// χ² of the μ histogram.
    pub chi2: f64,
    /// Its degrees of freedom.
    pub dof: usize,
}

fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let n = n + n % 2;
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + h * i as f64);
    }
    s * h / 3.0
}

fn chi2_limit(dof: usize) -> f64 {
    dof as f64 + 4.0 * (2.0 * dof as f64).sqrt()
}

/// Checks a phase function with `samples` draws (≥ 10 000 recommended; 200 000 is thorough).
///
/// ```
/// let r = optics::check::phase_function(&optics::phase::HenyeyGreenstein::new(0.5).unwrap(), 50_000, 1).unwrap();
/// assert!((r.mean_cosine_integral - 0.5).abs() < 1e-3);
/// ```
pub fn phase_function(phase: &dyn PhaseFunction, samples: usize, seed: u64) -> Result<PhaseReport, CheckError> {
    let grid = 20_000;
    for i in 0..=grid {
        let mu = -1.0 + 2.0 * i as f64 / grid as f64;
        let p = phase.pdf(mu);
        if !(p.is_finite() && p >= 0.0) {
            return fail("pdf finite and non-negative", format!("p({mu}) = {p}"));
        }
    }
    let norm = TAU * simpson(|m| phase.pdf(m), -1.0, 1.0, grid);
    if (norm - 1.0).abs() > 1e-3 {
        return fail("pdf normalised", format!("2π ∫ p dμ = {norm}, expected 1 ± 1e-3"));
    }
    let g_int = TAU * simpson(|m| m * phase.pdf(m), -1.0, 1.0, grid);
    let m2 = TAU * simpson(|m| m * m * phase.pdf(m), -1.0, 1.0, grid);
    let g_decl = phase.mean_cosine();
    if (g_decl - g_int).abs() > 1e-3 {
        return fail("mean cosine", format!("mean_cosine() = {g_decl}, but 2π ∫ μ p dμ = {g_int}"));
    }
    let n = samples.max(1000);
    let bins = 50;
    let mut hist = vec![0usize; bins];
    let mut sum = 0.0;
    let mut rng = ray_rng(seed, 0);
    for _ in 0..n {
        let mu = phase.sample_cos_theta(&mut rng);
        if !(-1.0..=1.0).contains(&mu) {
            return fail("sample in [-1, 1]", format!("sample_cos_theta returned {mu}"));
        }
        sum += mu;
        hist[(((mu + 1.0) * 0.5 * bins as f64) as usize).min(bins - 1)] += 1;
    }
    let mean = sum / n as f64;
    let se = ((m2 - g_int * g_int).max(0.0) / n as f64).sqrt();
    if (mean - g_int).abs() > 4.0 * se + 1e-12 {
        return fail("sampled mean cosine", format!("sampled {mean}, pdf gives {g_int}, |Δ| > 4σ = {}", 4.0 * se));
    }
    let (chi2, dof) = chi2_of(&hist, n, |b| {
        let a = -1.0 + 2.0 * b as f64 / bins as f64;
        TAU * simpson(|m| phase.pdf(m), a, a + 2.0 / bins as f64, 200)
    });
    if chi2 > chi2_limit(dof) {
        return fail("sampling consistent with pdf", format!("χ² = {chi2:.1} for {dof} dof (limit {:.1})", chi2_limit(dof)));
    }
    Ok(PhaseReport { normalisation: norm, mean_cosine_integral: g_int, mean_cosine_sampled: mean, mean_cosine_std_error: se, chi2, dof })
}

/// χ² of a histogram against bin probabilities; bins expecting < 5 counts are pooled.
fn chi2_of(hist: &[usize], n: usize, prob: impl Fn(usize) -> f64) -> (f64, usize) {
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pool_obs, mut pool_exp) = (0.0, 0.0);
    for (b, &obs) in hist.iter().enumerate() {
        let e = prob(b) * n as f64;
        if e < 5.0 {
            pool_obs += obs as f64;
            pool_exp += e;
            continue;
        }
        chi2 += (obs as f64 - e).powi(2) / e;
        dof += 1;
    }
    if pool_exp >= 5.0 {
        chi2 += (pool_obs - pool_exp).powi(2) / pool_exp;
        dof += 1;
    } else if pool_exp > 0.0 || pool_obs > 0.0 {
        // Too few expected to test: only flag gross excess.
        if pool_obs > 5.0 * pool_exp + 20.0 {
            chi2 += f64::INFINITY;
        }
    }
    (chi2, dof.saturating_sub(1).max(1))
}

/// Numbers measured by [`reflection_model`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectionReport {
    /// Smallest ∫ pdf dω + delta fraction over the tested incidences.
    pub min_total_probability: f64,
    /// Largest of them.
    pub max_total_probability: f64,
    /// Largest χ² of cos θ_out (0 for a pure mirror).
    pub max_chi2: f64,
    /// Samples drawn in total.
    pub samples: usize,
}

/// Checks a reflection model with `samples` draws per tested incidence (≥ 10 000 recommended).
///
/// ```
/// let r = optics::check::reflection_model(&optics::reflection::Lambertian, 20_000, 1).unwrap();
/// assert!((r.min_total_probability - 1.0).abs() < 1e-3);
/// ```
pub fn reflection_model(model: &dyn ReflectionModel, samples: usize, seed: u64) -> Result<ReflectionReport, CheckError> {
    let n = samples.max(1000);
    let normals =
        [Vector3::z_axis(), Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8)), Unit::new_normalize(Vector3::new(-1.0, 0.2, -0.1))];
    let incidences_deg: [f64; 4] = [0.0, 30.0, 60.0, 85.0];
    let delta = model.delta_fraction();
    if !(0.0..=1.0).contains(&delta) {
        return fail("delta fraction in [0, 1]", format!("delta_fraction() = {delta}"));
    }
    let mut rep = ReflectionReport { min_total_probability: f64::INFINITY, max_total_probability: 0.0, max_chi2: 0.0, samples: 0 };
    let mut rng = ray_rng(seed, 1);
    for (ni, normal) in normals.iter().enumerate() {
        for (ii, &deg) in incidences_deg.iter().enumerate() {
            // Incident direction: angle `deg` from −n, arbitrary azimuth.
            let back = Unit::new_unchecked(-normal.into_inner());
            let incident = direction_about(&back, deg.to_radians().cos(), 0.7 + ni as f64 + ii as f64);
            let mirror_dir = mirror(&incident, normal);
            // ∫ pdf over the hemisphere on a (μ, φ) midpoint grid.
            let (nm, nphi) = (200, 128);
            let bins = 10;
            let mut band = vec![0.0; bins];
            let mut total = 0.0;
            let mut has_pdf = true;
            for i in 0..nm {
                let mu = (i as f64 + 0.5) / nm as f64;
                for j in 0..nphi {
                    let phi = TAU * (j as f64 + 0.5) / nphi as f64;
                    let out = direction_about(normal, mu, phi);
                    match model.pdf(&incident, normal, &out) {
                        Some(p) => {
                            if !(p.is_finite() && p >= 0.0) {
                                return fail("pdf finite and non-negative", format!("pdf = {p}"));
                            }
                            let w = p * (1.0 / nm as f64) * (TAU / nphi as f64);
                            total += w;
                            band[((mu * bins as f64) as usize).min(bins - 1)] += w;
                        }
                        None => has_pdf = false,
                    }
                }
            }
            let total_prob = if has_pdf { total + delta } else { delta };
            if (total_prob - 1.0).abs() > 1e-3 {
                return fail(
                    "energy not created (∫ pdf dω + delta fraction = 1)",
                    format!("{total_prob} at incidence {deg}° (∫ pdf dω = {total}, delta = {delta})"),
                );
            }
            rep.min_total_probability = rep.min_total_probability.min(total_prob);
            rep.max_total_probability = rep.max_total_probability.max(total_prob);
            let mut hist = vec![0usize; bins];
            let mut mirrors = 0usize;
            let mut diffuse = 0usize;
            for _ in 0..n {
                let r = model.reflect(&incident, normal, &mut rng);
                let d = r.direction;
                if (d.norm() - 1.0).abs() > 1e-9 {
                    return fail("unit direction", format!("|d| = {}", d.norm()));
                }
                let c = d.dot(normal);
                if c <= 0.0 {
                    return fail("no penetration", format!("direction · normal = {c} at incidence {deg}°"));
                }
                if (d.into_inner() - mirror_dir.into_inner()).norm() < 1e-9 {
                    mirrors += 1;
                } else {
                    diffuse += 1;
                    hist[((c * bins as f64) as usize).min(bins - 1)] += 1;
                }
            }
            rep.samples += n;
            let sigma = (delta * (1.0 - delta) / n as f64).sqrt();
            let share = mirrors as f64 / n as f64;
            // A diffuse sample can coincide with the mirror only with probability 0.
            if (share - delta).abs() > 4.0 * sigma + 1e-12 {
                return fail("mirror share = delta fraction", format!("{share} mirror reflections, delta_fraction() = {delta}"));
            }
            if has_pdf && diffuse > 0 && total > 0.0 {
                let (chi2, dof) = chi2_of(&hist, diffuse, |b| band[b] / total);
                if chi2 > chi2_limit(dof) {
                    return fail(
                        "sampling consistent with pdf",
                        format!("χ² of cos θ_out = {chi2:.1} for {dof} dof (limit {:.1}) at incidence {deg}°", chi2_limit(dof)),
                    );
                }
                rep.max_chi2 = rep.max_chi2.max(chi2);
            } else if !has_pdf && diffuse > 0 {
                return fail("pure mirror", format!("pdf() is None but {diffuse} of {n} reflections were not mirror reflections"));
            }
        }
    }
    Ok(rep)
}
