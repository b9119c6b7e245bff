//! Phase functions: Henyey–Greenstein mean cosine and χ², the tabulated
//! sampler built from an HG table, and the plugin check on every built-in.

use std::f64::consts::PI;

use optics::phase::{HenyeyGreenstein, Isotropic, PhaseFunction, TabulatedPhase};
use optics::rng::ray_rng;

#[test]
fn hg_sampled_mean_cosine_is_g() {
    // Tolerance: 4 standard errors of the sample mean, σ² = <μ²> − g².
    let n = 200_000;
    for g in [-0.8, -0.3, 0.0, 0.5, 0.9] {
        let hg = HenyeyGreenstein::new(g).unwrap();
        let mut rng = ray_rng(11, (g * 100.0) as i64 as u64);
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let m = hg.sample_cos_theta(&mut rng);
            s += m;
            s2 += m * m;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        let se = (var / n as f64).sqrt();
        assert!((mean - g).abs() < 4.0 * se, "g = {g}: sampled {mean} ± {se}");
    }
}

#[test]
fn hg_histogram_matches_pdf_chi2() {
    // χ² over 40 equal μ bins, limit dof + 4√(2 dof); bin probabilities from the exact HG CDF.
    let n = 200_000;
    let bins = 40;
    for g in [-0.8, -0.3, 0.0, 0.5, 0.9] {
        let hg = HenyeyGreenstein::new(g).unwrap();
        let cdf = |mu: f64| -> f64 {
            if g == 0.0 {
                return 0.5 * (mu + 1.0);
            }
            // ∫₋₁^μ 2π p dμ' = (1 − g²)/(2g) [1/√(1+g²−2gμ) − 1/(1+g)]
            (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 + g * g - 2.0 * g * mu).sqrt() - 1.0 / (1.0 + g))
        };
        let mut hist = vec![0usize; bins];
        let mut rng = ray_rng(5, 1000u64.wrapping_add((g * 10.0) as i64 as u64));
        for _ in 0..n {
            let m = hg.sample_cos_theta(&mut rng);
            hist[(((m + 1.0) * 0.5 * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let mut chi2 = 0.0;
        for (b, &o) in hist.iter().enumerate() {
            let a = -1.0 + 2.0 * b as f64 / bins as f64;
            let e = n as f64 * (cdf(a + 2.0 / bins as f64) - cdf(a));
            chi2 += (o as f64 - e).powi(2) / e;
        }
        let dof = (bins - 1) as f64;
        assert!(chi2 < dof + 4.0 * (2.0 * dof).sqrt(), "g = {g}: χ² = {chi2}");
        assert!((cdf(1.0) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn tabulated_hg_reproduces_hg() {
    // An HG(g = 0.6) table on 721 θ rows (0.25°): pdf within 1 % of HG, mean
    // cosine within 2e-3 of g (linear interpolation error), sampled mean
    // within 4σ of the table's own g.
    let g = 0.6;
    let hg = HenyeyGreenstein::new(g).unwrap();
    let rows: Vec<(f64, f64)> = (0..=720).map(|i| (PI * i as f64 / 720.0, hg.pdf((PI * i as f64 / 720.0).cos()))).collect();
    let tab = TabulatedPhase::from_theta_rows(&rows).unwrap();
    for mu in [-1.0, -0.5, 0.0, 0.5, 0.9, 0.99, 1.0] {
        assert!((tab.pdf(mu) / hg.pdf(mu) - 1.0).abs() < 0.01, "μ = {mu}: {} vs {}", tab.pdf(mu), hg.pdf(mu));
    }
    assert!((tab.mean_cosine() - g).abs() < 2e-3, "table g = {}", tab.mean_cosine());
    let rep = optics::check::phase_function(&tab, 200_000, 3).unwrap();
    assert!((rep.mean_cosine_sampled - tab.mean_cosine()).abs() < 4.0 * rep.mean_cosine_std_error);
    assert!((rep.mean_cosine_sampled - g).abs() < 4.0 * rep.mean_cosine_std_error + 2e-3);
}

#[test]
fn tabulated_file_round_trip_and_errors() {
    let dir = std::env::temp_dir().join(format!("optics-phase-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("iso.txt");
    std::fs::write(&p, "theta_deg p\n0 1\n90, 1 # comment\n180 1\n").unwrap();
    let t = TabulatedPhase::read_file(&p).unwrap();
    assert!((t.pdf(0.3) - 0.25 / PI).abs() < 1e-12);
    std::fs::write(&p, "0 1\n90 x\n180 1\n").unwrap();
    let e = TabulatedPhase::read_file(&p).unwrap_err().to_string();
    assert!(e.contains("line 2"), "{e}");
    std::fs::write(&p, "0 1\n170 1\n").unwrap();
    let e = TabulatedPhase::read_file(&p).unwrap_err().to_string();
    assert!(e.contains("180"), "{e}");
    std::fs::write(&p, "0 1\n90 -1\n180 1\n").unwrap();
    assert!(TabulatedPhase::read_file(&p).is_err());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plugin_check_passes_for_every_builtin_phase_function() {
    let mut all: Vec<Box<dyn PhaseFunction>> = vec![Box::new(Isotropic)];
    for g in [-0.8, 0.0, 0.5, 0.9] {
        all.push(Box::new(HenyeyGreenstein::new(g).unwrap()));
    }
    let hg = HenyeyGreenstein::new(-0.3).unwrap();
    let rows: Vec<(f64, f64)> = (0..=180).map(|i| ((i as f64).to_radians(), hg.pdf((i as f64).to_radians().cos()))).collect();
    all.push(Box::new(TabulatedPhase::from_theta_rows(&rows).unwrap()));
    for p in &all {
        optics::check::phase_function(p.as_ref(), 100_000, 9).unwrap_or_else(|e| panic!("{p:?}: {e}"));
    }
}

/// A deliberately wrong phase function: the check must reject it.
#[derive(Debug)]
struct Wrong;
impl PhaseFunction for Wrong {
    fn pdf(&self, _mu: f64) -> f64 {
        0.25 / PI
    }
    fn sample_cos_theta(&self, rng: &mut dyn rand::Rng) -> f64 {
        // Samples forward-peaked although the pdf is isotropic.
        optics::rng::uniform01(rng).sqrt()
    }
    fn mean_cosine(&self) -> f64 {
        0.0
    }
}

#[test]
fn plugin_check_rejects_inconsistent_sampler() {
    let e = optics::check::phase_function(&Wrong, 20_000, 1).unwrap_err();
    assert!(e.property.contains("sample"), "{e}");
}
