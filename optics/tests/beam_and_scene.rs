//! The laser source (profiles, D86, caustic) and mesh validation.

use optics::beam::{D86_FRACTION, RadialTable};
use optics::nalgebra::Point3;
use optics::rng::ray_rng;
use optics::{BeamProfile, Caustic, DiameterDefinition, LaserBeam, Orientation, Scene, SceneError, SceneOptions, SurfaceOptics};

fn radii_at(beam: &LaserBeam, z: f64, n: usize) -> Vec<f64> {
    let s = beam.sampler(9, 1e-3, 0.0);
    (0..n as u64)
        .map(|i| {
            let mut rng = ray_rng(9, i);
            let (o, d) = s.ray(i, &mut rng);
            let t = (z - o.z) / d.z;
            let p = o + d.into_inner() * t;
            ((p.x - beam.center_m[0]).powi(2) + (p.y - beam.center_m[1]).powi(2)).sqrt()
        })
        .collect()
}

#[test]
fn gaussian_one_over_e2_diameter_is_d86() {
    // Fraction of rays inside the 1/e² radius = 1 − e⁻² (86.47 %): the cross-section
    // is stratified (R2 sequence), so the error is far below the binomial 4σ used here.
    for def in [DiameterDefinition::OneOverESquared, DiameterDefinition::D86] {
        let mut b = LaserBeam::gaussian(1.0, 1070e-9, 100e-6);
        b.profile = BeamProfile::Gaussian { diameter_m: 100e-6, definition: def };
        let r = radii_at(&b, 0.0, 50_000);
        let inside = r.iter().filter(|&&x| x <= 50e-6).count() as f64 / r.len() as f64;
        let sigma = (D86_FRACTION * (1.0 - D86_FRACTION) / r.len() as f64).sqrt();
        assert!((inside - D86_FRACTION).abs() < 4.0 * sigma, "{def:?}: {inside}");
    }
}

#[test]
fn top_hat_d86_and_ring_limits() {
    // Top-hat given as D86 = 100 µm: edge radius 50 µm / √0.8647; 86.47 % inside 50 µm.
    let mut b = LaserBeam::gaussian(1.0, 1070e-9, 100e-6);
    b.profile = BeamProfile::TopHat { diameter_m: 100e-6, definition: DiameterDefinition::D86 };
    let r = radii_at(&b, 0.0, 40_000);
    let edge = 50e-6 / D86_FRACTION.sqrt();
    assert!(r.iter().all(|&x| x <= edge * (1.0 + 1e-12)));
    let inside = r.iter().filter(|&&x| x <= 50e-6).count() as f64 / r.len() as f64;
    assert!((inside - D86_FRACTION).abs() < 4.0 * (D86_FRACTION * (1.0 - D86_FRACTION) / r.len() as f64).sqrt());
    b.profile = BeamProfile::Ring { outer_diameter_m: 100e-6, inner_diameter_m: 60e-6 };
    let r = radii_at(&b, 0.0, 10_000);
    assert!(r.iter().all(|&x| (30e-6 * (1.0 - 1e-12)..=50e-6 * (1.0 + 1e-12)).contains(&x)));
}

#[test]
fn caustic_follows_the_gaussian_beam_law() {
    // <r²> = w(z)²/2 with w(z) = w₀ √(1 + (z − z_f)²/z_R²), z_R = π w₀²/(M² λ).
    // Tolerance 4/√N relative (r² is exponential with mean w²/2).
    let mut b = LaserBeam::gaussian(1.0, 1070e-9, 100e-6);
    b.caustic = Caustic::BeamQuality { m2: 1.5 };
    b.focal_height_m = -0.5e-3; // focus 0.5 mm below the top
    let w0 = 50e-6;
    let zr = std::f64::consts::PI * w0 * w0 / (1.5 * 1070e-9);
    assert!((b.rayleigh_length_m() - zr).abs() < 1e-15);
    let n = 60_000;
    for z in [-0.5e-3, 0.0, 2.0e-3, -3.0e-3] {
        let r = radii_at(&b, z, n);
        let mean_r2 = r.iter().map(|x| x * x).sum::<f64>() / n as f64;
        let w = w0 * (1.0 + ((z + 0.5e-3) / zr).powi(2)).sqrt();
        let expect = 0.5 * w * w;
        assert!((mean_r2 / expect - 1.0).abs() < 4.0 / (n as f64).sqrt(), "z = {z}: {mean_r2} vs {expect}");
    }
    // Collimated: the radius does not change.
    b.caustic = Caustic::Collimated;
    let (a, c) = (radii_at(&b, 0.0, 1000), radii_at(&b, -5e-3, 1000));
    assert!(a.iter().zip(&c).all(|(x, y)| (x - y).abs() < 1e-15));
}

#[test]
fn tabulated_profile_reproduces_a_top_hat() {
    let mut b = LaserBeam::gaussian(1.0, 1070e-9, 100e-6);
    b.profile = BeamProfile::Tabulated(RadialTable { radius_m: vec![0.0, 50e-6, 50.0001e-6], intensity: vec![1.0, 1.0, 0.0] });
    b.validate().unwrap();
    let r = radii_at(&b, 0.0, 20_000);
    // Uniform disc: P(r < 25 µm) = 1/4 (4σ binomial).
    let q = r.iter().filter(|&&x| x < 25e-6).count() as f64 / r.len() as f64;
    assert!((q - 0.25).abs() < 4.0 * (0.25f64 * 0.75 / r.len() as f64).sqrt(), "{q}");
    assert!(r.iter().all(|&x| x <= 50.0001e-6));
    let bad = RadialTable { radius_m: vec![1e-6, 2e-6], intensity: vec![1.0, 1.0] };
    b.profile = BeamProfile::Tabulated(bad);
    assert!(b.validate().unwrap_err().to_string().contains("r = 0"));
}

#[test]
fn beam_validation_names_the_field() {
    let mut b = LaserBeam::gaussian(-1.0, 1070e-9, 100e-6);
    assert!(b.validate().unwrap_err().to_string().contains("power_w"));
    b.power_w = 1.0;
    b.axis = [0.0, 0.0, 1.0];
    assert!(b.validate().unwrap_err().to_string().contains("axis"));
    b.axis = [0.0, 0.0, -1.0];
    b.caustic = Caustic::BeamQuality { m2: 0.5 };
    assert!(b.validate().unwrap_err().to_string().contains("m2"));
}

fn quad() -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    (
        vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(1.0, 1.0, 0.0), Point3::new(0.0, 1.0, 0.0)],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

#[test]
fn scene_rejects_bad_meshes_naming_the_element() {
    let s = SurfaceOptics::fixed(0.5).unwrap();
    let (mut v, t) = quad();
    v[2].y = f64::NAN;
    assert!(matches!(Scene::new(v, t, s, SceneOptions::default()), Err(SceneError::NonFiniteVertex { vertex: 2, .. })));
    let (v, mut t) = quad();
    t[1][2] = 9;
    assert!(matches!(Scene::new(v, t, s, SceneOptions::default()), Err(SceneError::IndexOutOfRange { triangle: 1, index: 9, .. })));
    let (v, mut t) = quad();
    t[1] = [0, 3, 2]; // flipped
    let e = Scene::new(v.clone(), t.clone(), s, SceneOptions::default()).unwrap_err();
    match e {
        SceneError::InconsistentOrientation { first: 0, second: 1, a, b } => assert!(matches!((a, b), (0, 2) | (2, 0)), "{a} {b}"),
        other => panic!("{other}"),
    }
    // Repair flips the flipped one back (area tie: the first triangle's orientation wins).
    let r = Scene::new(v, t, s, SceneOptions { orientation: Orientation::Repair, ..Default::default() }).unwrap();
    assert_eq!(r.flipped_triangles(), 1);
    assert!(r.normal(0).z > 0.0 && r.normal(1).z > 0.0);
    // Degenerate triangles are skipped, not fatal.
    let (v, mut t) = quad();
    t.push([0, 0, 1]);
    let d = Scene::new(v, t, s, SceneOptions::default()).unwrap();
    assert_eq!(d.degenerate_triangles(), 1);
    assert_eq!(d.areas_m2()[2], 0.0);
}
