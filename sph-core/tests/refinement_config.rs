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
