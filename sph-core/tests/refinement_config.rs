//! Bad refinement configurations are rejected with the field named.

use sph_core::refinement::{RefinementConfig, RefinementConfigError};

fn parse(extra: &str) -> Result<RefinementConfig, String> {
    let text =
        format!("finest_spacing_m = 2e-5\nlevels = 3\nreference_point_m = [1e-3, 8e-4, 1.44e-3]\nvelocity_m_s = [0.1, 0.0, 0.0]\n{extra}");
    toml::from_str::<RefinementConfig>(&text).map_err(|e| e.to_string())
}

const BOXES: &str = "[[zones]]\ntype = \"box\"\nmin_offset_m = [-6e-4, -3e-4, -9e-4]\nmax_offset_m = [2e-4, 3e-4, 1e-4]\n\
[[zones]]\ntype = \"box\"\nmin_offset_m = [-7.4e-4, -4.4e-4, -1.04e-3]\nmax_offset_m = [3.4e-4, 4.4e-4, 2.4e-4]\n";

fn field(e: RefinementConfigError) -> String {
    match e {
        RefinementConfigError::Invalid { field, .. } => field,
    }
}

#[test]
fn valid_config_parses_and_validates() {
    let c = parse(BOXES).unwrap();
    c.validate().unwrap();
    assert_eq!(c.interval_steps, 10);
    assert!(!c.allow_molten);
}

#[test]
fn unknown_key_is_rejected() {
    let e = parse(&format!("{BOXES}spacing_ratio = 2\n")).unwrap_err();
    assert!(e.contains("spacing_ratio"), "{e}");
}

#[test]
fn wrong_zone_count_is_rejected() {
    let c = parse("[[zones]]\ntype = \"beam-cylinder\"\nradius_m = 3e-4\ndepth_m = 9e-4\n").unwrap();
    let e = c.validate().unwrap_err();
    assert_eq!(field(e.clone()), "zones", "{e}");
    assert!(e.to_string().contains("3 levels need 2 zones"), "{e}");
}

#[test]
fn zones_without_the_nesting_gap_are_rejected() {
    // The middle zone is only 0.04 mm larger: less than (2 + 0.5) × 0.04 mm.
    let tight = "[[zones]]\ntype = \"box\"\nmin_offset_m = [-6e-4, -3e-4, -9e-4]\nmax_offset_m = [2e-4, 3e-4, 1e-4]\n\
[[zones]]\ntype = \"box\"\nmin_offset_m = [-6.4e-4, -3.4e-4, -9.4e-4]\nmax_offset_m = [2.4e-4, 3.4e-4, 1.4e-4]\n";
    let e = parse(tight).unwrap().validate().unwrap_err();
    assert_eq!(field(e.clone()), "zones[1]", "{e}");
    assert!(e.to_string().contains("gap"), "{e}");
}

#[test]
fn non_positive_spacing_is_rejected() {
    let mut c = parse(BOXES).unwrap();
    c.finest_spacing_m = 0.0;
    assert_eq!(field(c.validate().unwrap_err()), "finest_spacing_m");
}

#[test]
fn finest_zone_must_contain_the_beam() {
    let off = "[[zones]]\ntype = \"box\"\nmin_offset_m = [1e-4, -3e-4, -9e-4]\nmax_offset_m = [5e-4, 3e-4, 1e-4]\n\
[[zones]]\ntype = \"box\"\nmin_offset_m = [-1e-3, -1e-3, -2e-3]\nmax_offset_m = [1e-3, 1e-3, 1e-3]\n";
    let e = parse(off).unwrap().validate().unwrap_err();
    assert_eq!(field(e.clone()), "zones[0]", "{e}");
    assert!(e.to_string().contains("beam"), "{e}");
}

/// A block whose lattice could not be indexed (a spacing mistyped by 10³) is
/// refused at once, naming the shapes, by both the plain and the refined fill.
#[test]
fn a_block_too_fine_to_index_is_refused_before_the_scan() {
    use sph_core::geometry::{Shape, ShapeOp};
    use sph_core::kernel::{Dimension, WendlandC2};
    use sph_core::nalgebra::Vector3;
    use sph_core::refinement::{Refiner, ZoneShape};
    use sph_core::{BlockSpec, Domain, MaterialSlot, Solver, SolverConfig, TaitEos};
    let al = materials::MaterialRegistry::with_builtins().get("Al").unwrap();
    let l = 1e-3;
    let new_solver = |dx: f64| {
        let mut cfg = SolverConfig::new(Domain::new(Dimension::Three, Vector3::zeros(), Vector3::repeat(l)));
        cfg.fluid = false;
        Solver::new(WendlandC2, cfg, vec![MaterialSlot { model: al.clone(), eos: TaitEos::default() }], dx, 1.3).unwrap()
    };
    let block = BlockSpec {
        material: 0,
        shapes: vec![(ShapeOp::Fill, Shape::Box { min_m: Vector3::zeros(), max_m: Vector3::repeat(l) })],
        temperature_k: 300.0,
        velocity_m_s: Vector3::zeros(),
        wall: false,
        fixed_temperature: false,
    };
    // 20 nm in a 1 mm cube: 1.25e14 sites (scanning them would take hours).
    let e = new_solver(2e-8).add_block(&block).unwrap_err().to_string();
    assert!(e.contains("block.shapes") && e.contains("lattice sites"), "{e}");
    let mut s = new_solver(4e-8);
    let refinement = RefinementConfig {
        enabled: true,
        finest_spacing_m: 2e-8,
        levels: 2,
        zones: vec![ZoneShape::Box { min_offset_m: Vector3::repeat(-1e-4), max_offset_m: Vector3::repeat(1e-4) }],
        reference_point_m: Vector3::repeat(0.5 * l),
        velocity_m_s: Vector3::zeros(),
        interval_steps: 1,
        merge_hysteresis: 0.5,
        grading_width: 0.0,
        allow_molten: false,
    };
    let mut refiner = Refiner::for_solver(&refinement, &s).unwrap();
    let e = refiner.add_refined_block(&mut s, &block).unwrap_err().to_string();
    assert!(e.contains("block.shapes") && e.contains("lattice sites"), "{e}");
    assert_eq!(s.particles().len(), 0);
}
