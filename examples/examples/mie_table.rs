//! A Mie phase function brought in as a table: the way a user plugs in
//! scattering by real droplets without writing Rust.
//!
//! The shipped file `examples/data/mie_al_1um_1064nm.txt` holds the
//! unpolarised Mie phase function (|S₁|² + |S₂|²)/2 of a 1 µm aluminium
//! sphere (ñ = 1.376 + 10.24i, solid Al at 1064 nm, Rakić 1995) in vacuum,
//! 0.5° rows. It was written by this example's own Bohren & Huffman (1983,
//! Appendix A, BHMIE) implementation: `-- --write PATH` regenerates it. The
//! example loads the table with `optics::phase::TabulatedPhase::read_file`,
//! runs the plugin check, compares the table's mean cosine with the Mie
//! asymmetry parameter (reference: g ≈ +0.43, albedo ≈ 0.96 from miepython,
//! /shared/reference/optics.md) and traces a capillary with it.
//!
//! `cargo run --release -p keyhole-examples --example mie_table`

use std::f64::consts::PI;
use std::sync::Arc;

use optics::nalgebra::Complex;
use optics::phase::{PhaseFunction, TabulatedPhase};
use optics::synthetic::Capillary;
use optics::{LaserBeam, Scene, SceneOptions, SurfaceOptics, TraceConfig, VolumeScattering};

/// Mie efficiencies, asymmetry parameter and the unpolarised |S|² on `mu`.
struct Mie {
    q_ext: f64,
    q_sca: f64,
    g: f64,
    s2: Vec<f64>,
}

/// Bohren & Huffman's BHMIE: size parameter `x`, relative index `m` (n + ik), cosines `mu`.
// Bohren & Huffman index the series by n directly; an iterator would obscure the recurrences.
#[allow(clippy::needless_range_loop)]
fn bhmie(x: f64, m: Complex<f64>, mu: &[f64]) -> Mie {
    let nstop = (x + 4.0 * x.powf(1.0 / 3.0) + 2.0).ceil() as usize;
    let y = m * x;
    let nmx = (nstop as f64).max(y.norm()).ceil() as usize + 15;
    // Logarithmic derivative D_n(mx), downward recurrence.
    let mut d = vec![Complex::new(0.0, 0.0); nmx + 1];
    for n in (2..=nmx).rev() {
        let en = Complex::new(n as f64, 0.0) / y;
        d[n - 1] = en - Complex::new(1.0, 0.0) / (d[n] + en);
    }
    let (mut psi0, mut psi1) = (x.cos(), x.sin());
    let (mut chi0, mut chi1) = (-x.sin(), x.cos());
    let mut xi1 = Complex::new(psi1, -chi1);
    let mut s1 = vec![Complex::new(0.0, 0.0); mu.len()];
    let mut s2 = vec![Complex::new(0.0, 0.0); mu.len()];
    let mut pi0 = vec![0.0; mu.len()];
    let mut pi1 = vec![1.0; mu.len()];
    let (mut q_sca, mut q_ext, mut g_sum) = (0.0, 0.0, 0.0);
    let (mut an_prev, mut bn_prev) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for n in 1..=nstop {
        let en = n as f64;
        let fn_ = (2.0 * en + 1.0) / (en * (en + 1.0));
        let psi = (2.0 * en - 1.0) * psi1 / x - psi0;
        let chi = (2.0 * en - 1.0) * chi1 / x - chi0;
        let xi = Complex::new(psi, -chi);
        let da = d[n] / m + en / x;
        let db = d[n] * m + en / x;
        let an = (da * psi - psi1) / (da * xi - xi1);
        let bn = (db * psi - psi1) / (db * xi - xi1);
        q_sca += (2.0 * en + 1.0) * (an.norm_sqr() + bn.norm_sqr());
        q_ext += (2.0 * en + 1.0) * (an.re + bn.re);
        g_sum += (2.0 * en + 1.0) / (en * (en + 1.0)) * (an * bn.conj()).re;
        if n > 1 {
            let e = en - 1.0;
            g_sum += e * (e + 2.0) / (e + 1.0) * (an_prev * an.conj() + bn_prev * bn.conj()).re;
        }
        for j in 0..mu.len() {
            let pi = pi1[j];
            let tau = en * mu[j] * pi - (en + 1.0) * pi0[j];
            s1[j] += (an * pi + bn * tau) * fn_;
            s2[j] += (an * tau + bn * pi) * fn_;
            pi1[j] = ((2.0 * en + 1.0) * mu[j] * pi - (en + 1.0) * pi0[j]) / en;
            pi0[j] = pi;
        }
        (an_prev, bn_prev) = (an, bn);
        psi0 = psi1;
        psi1 = psi;
        chi0 = chi1;
        chi1 = chi;
        xi1 = Complex::new(psi1, -chi1);
    }
    let q_sca_v = 2.0 / (x * x) * q_sca;
    Mie {
        q_ext: 2.0 / (x * x) * q_ext,
        q_sca: q_sca_v,
        g: 4.0 / (x * x * q_sca_v) * g_sum,
        s2: s1.iter().zip(&s2).map(|(a, b)| 0.5 * (a.norm_sqr() + b.norm_sqr())).collect(),
    }
}

const TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/mie_al_1um_1064nm.txt");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (diameter_m, wavelength_m, m) = (1e-6, 1064e-9, Complex::new(1.376, 10.24));
    let x = PI * diameter_m / wavelength_m;
    let thetas: Vec<f64> = (0..=360).map(|i| (0.5 * i as f64).to_radians()).collect();
    let mu: Vec<f64> = thetas.iter().map(|t| t.cos()).collect();
    let mie = bhmie(x, m, &mu);
    println!(
        "BHMIE, 1 µm Al at 1064 nm: x = {x:.4}, Q_ext = {:.4}, Q_sca = {:.4}, albedo = {:.3}, g = {:.4}",
        mie.q_ext,
        mie.q_sca,
        mie.q_sca / mie.q_ext,
        mie.g
    );
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--write") {
        let path = args.get(i + 1).map(String::as_str).unwrap_or(TABLE);
        let mut text = format!(
            "# Unpolarised Mie phase function (|S1|^2 + |S2|^2)/2 (unnormalised) of a {} um sphere, n + ik = {} + {}i, in vacuum at {} nm.\n\
             # Computed with Bohren & Huffman BHMIE (examples/examples/mie_table.rs). Q_ext = {:.6}, Q_sca = {:.6}, g = {:.6}.\n\
             theta_deg p\n",
            diameter_m * 1e6,
            m.re,
            m.im,
            wavelength_m * 1e9,
            mie.q_ext,
            mie.q_sca,
            mie.g
        );
        for (t, p) in thetas.iter().zip(&mie.s2) {
            text += &format!("{:.1} {:.9e}\n", t.to_degrees(), p);
        }
        std::fs::write(path, text)?;
        println!("wrote {path}");
    }
    let table = TabulatedPhase::read_file(TABLE)?;
    let report = optics::check::phase_function(&table, 200_000, 2)?;
    println!(
        "table {TABLE}: plugin check passed, g(table) = {:.4}, g(BHMIE) = {:.4}, g(miepython reference) = 0.43; sampled g = {:.4} ± {:.4}",
        table.mean_cosine(),
        mie.g,
        report.mean_cosine_sampled,
        report.mean_cosine_std_error
    );
    let al = materials::MaterialRegistry::with_builtins().get("Al")?;
    let mesh = Capillary::default().mesh();
    let scene = Scene::new(mesh.vertices, mesh.triangles, SurfaceOptics::from_material(al.as_ref(), 1070e-9)?, SceneOptions::default())?;
    let mut beam = LaserBeam::gaussian(1000.0, 1070e-9, 100e-6);
    beam.center_m = [0.025e-3, 0.0];
    let mut config = TraceConfig::specular(50_000);
    config.volume = Some(VolumeScattering { coefficient_per_m: 3500.0, phase: Arc::new(table), albedo: mie.q_sca / mie.q_ext });
    let r = optics::trace(&scene, &beam, &config, 11)?;
    println!(
        "Mie droplets (λ_v = 3.5/mm, ω = {:.3}): P_abs = {:.1} W, P_vapour = {:.1} W, escaped {:.1} W, balance {:.1e}",
        mie.q_sca / mie.q_ext,
        r.power_absorbed_w,
        r.power_vapour_w,
        r.power_escaped_w,
        r.balance_residual()
    );
    Ok(())
}
