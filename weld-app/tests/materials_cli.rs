//! `weld-app materials ...` through the real binary.

use std::process::Command;

fn weld_app(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_weld-app")).args(args).output().expect("weld-app runs")
}

#[test]
fn show_json_has_every_property_with_units() {
    let out = weld_app(&["materials", "show", "Ti6Al4V", "--json", "--temperatures", "300,1900,2500"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert_eq!(v["name"], "Ti6Al4V");
    assert_eq!(v["temperatures"]["values"].as_array().unwrap().len(), 3);
    let names: Vec<&str> = v["properties"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    for required in [
        "density",
        "thermal_conductivity",
        "specific_heat",
        "specific_enthalpy",
        "liquid_fraction",
        "dynamic_viscosity",
        "surface_tension",
        "surface_tension_gradient",
        "saturation_pressure",
        "recoil_pressure",
        "evaporation_mass_flux",
        "evaporation_heat_flux",
    ] {
        assert!(names.contains(&required), "missing {required}");
    }
    for p in v["properties"].as_array().unwrap() {
        assert!(!p["unit"].as_str().unwrap().is_empty());
        assert_eq!(p["values"].as_array().unwrap().len(), 3);
    }
    // density at 300 K is the table value interpolated between 298 K (4420) and T_s
    let rho = v["properties"][0]["values"][0].as_f64().unwrap();
    assert!((rho - 4420.0).abs() < 1.0, "{rho}");
    for c in ["molar_mass", "solidus", "liquidus", "boiling", "latent_heat_fusion", "latent_heat_evaporation"] {
        assert!(v["constants"][c]["unit"].is_string(), "{c}");
    }
    assert!(v["optics"]["solid"]["n"].as_f64().unwrap() > 3.0);
}

#[test]
fn list_names_the_builtins() {
    let out = weld_app(&["materials", "list"]);
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    for n in ["Al", "AlMg3", "Ti6Al4V"] {
        assert!(s.contains(n), "{s}");
    }
}

#[test]
fn check_accepts_the_example_file_and_rejects_a_broken_one() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../cases/materials/example_alloy.toml");
    let out = weld_app(&["materials", "check", example]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("ExampleAlSi10"));

    let dir = std::env::temp_dir().join(format!("keyhole-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.toml");
    let text = std::fs::read_to_string(example).unwrap().replace("[293.0, 150.0]", "[293.0, -150.0]");
    std::fs::write(&broken, text).unwrap();
    let out = weld_app(&["materials", "check", broken.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("thermal_conductivity_w_m_k") && err.contains("broken.toml") && err.contains("-150"), "{err}");
}

#[test]
fn unknown_material_exits_non_zero_listing_known_names() {
    let out = weld_app(&["materials", "show", "Unobtainium"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown material `Unobtainium`") && err.contains("Ti6Al4V"), "{err}");
}

#[test]
fn bad_temperature_is_a_usage_error() {
    let out = weld_app(&["materials", "show", "Al", "--temperatures", "300,-5"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--temperatures"));
}

#[test]
fn toml_template_round_trips_through_check() {
    let out = weld_app(&["materials", "show", "AlMg3", "--toml"]);
    assert!(out.status.success());
    let dir = std::env::temp_dir().join(format!("keyhole-cli-t-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("almg3.toml");
    std::fs::write(&f, &out.stdout).unwrap();
    let out = weld_app(&["materials", "check", f.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}
