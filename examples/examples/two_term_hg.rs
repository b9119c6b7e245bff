//! A user-written phase function outside the `optics` crate: the two-term
//! Henyey–Greenstein function (Kattawar 1975)
//!
//!   p(μ) = α HG(μ; g₁) + (1 − α) HG(μ; g₂),
//!
//! with mean cosine α g₁ + (1 − α) g₂, sampled by choosing a lobe with
//! probability α and inverting that lobe's CDF. It is run through the public
//! plugin check and then used for volume scattering in a capillary trace.
//!
//! `cargo run --release -p keyhole-examples --example two_term_hg`

use std::f64::consts::FRAC_1_PI;
use std::sync::Arc;

use optics::phase::PhaseFunction;
use optics::rand::Rng;
use optics::synthetic::Capillary;
use optics::{LaserBeam, Scene, SceneOptions, SurfaceOptics, TraceConfig, VolumeScattering};

/// Two-term Henyey–Greenstein: a forward lobe g₁ > 0 and a backward lobe g₂ < 0.
#[derive(Debug, Clone, Copy)]
struct TwoTermHg {
    alpha: f64,
    g1: f64,
    g2: f64,
}

fn hg_pdf(g: f64, mu: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * mu;
    (1.0 - g * g) * 0.25 * FRAC_1_PI / (d * d.sqrt())
}

fn hg_sample(g: f64, xi: f64) -> f64 {
    if g.abs() < 1e-6 {
        return 1.0 - 2.0 * xi;
    }
    let q = (1.0 - g * g) / (1.0 - g + 2.0 * g * xi);
    ((1.0 + g * g - q * q) / (2.0 * g)).clamp(-1.0, 1.0)
}

impl PhaseFunction for TwoTermHg {
    fn pdf(&self, mu: f64) -> f64 {
        self.alpha * hg_pdf(self.g1, mu) + (1.0 - self.alpha) * hg_pdf(self.g2, mu)
    }
    fn sample_cos_theta(&self, rng: &mut dyn Rng) -> f64 {
        let pick = optics::rng::uniform01(rng);
        let xi = optics::rng::uniform01(rng);
        hg_sample(if pick < self.alpha { self.g1 } else { self.g2 }, xi)
    }
    fn mean_cosine(&self) -> f64 {
        self.alpha * self.g1 + (1.0 - self.alpha) * self.g2
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let phase = TwoTermHg { alpha: 0.8, g1: 0.7, g2: -0.4 };
    let report = optics::check::phase_function(&phase, 200_000, 1)?;
    println!(
        "plugin check passed: ∫p dΩ = {:.6}, g = {:.4} (sampled {:.4} ± {:.4}), χ² = {:.1} for {} dof",
        report.normalisation,
        report.mean_cosine_integral,
        report.mean_cosine_sampled,
        report.mean_cosine_std_error,
        report.chi2,
        report.dof
    );

    let al = materials::MaterialRegistry::with_builtins().get("Al")?;
    let mesh = Capillary::default().mesh();
    let scene = Scene::new(mesh.vertices, mesh.triangles, SurfaceOptics::from_material(al.as_ref(), 1070e-9)?, SceneOptions::default())?;
    let mut beam = LaserBeam::gaussian(1000.0, 1070e-9, 100e-6);
    beam.center_m = [0.025e-3, 0.0];
    let mut config = TraceConfig::specular(50_000);
    let clear = optics::trace(&scene, &beam, &config, 7)?;
    config.volume = Some(VolumeScattering { coefficient_per_m: 3500.0, phase: Arc::new(phase), albedo: 1.0 });
    let hazy = optics::trace(&scene, &beam, &config, 7)?;
    for (name, r) in [("clear vapour", &clear), ("two-term HG, λ_v = 3.5/mm", &hazy)] {
        println!(
            "{name:>28}: P_abs = {:6.1} W, escaped {:6.1} W, {:.2} reflections/ray, {} scattering events, balance {:.1e}",
            r.power_absorbed_w,
            r.power_escaped_w,
            r.mean_reflections(),
            r.scattering_events,
            r.balance_residual()
        );
    }
    Ok(())
}
