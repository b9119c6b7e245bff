//! TOML material files: equivalence with code-built data, and every class of
//! bad input returning its specific error that names the field.

use materials::{Curve, Material, MaterialData, MaterialError, MaterialModel, MaterialRegistry, MaterialSpec, OpticalState, builtin};

const EXAMPLE: &str = include_str!("../../cases/materials/example_alloy.toml");

fn probe_temperatures() -> Vec<f64> {
    (0..400).map(|i| 250.0 + 11.3 * i as f64).collect()
}

/// Every property of two models agrees bit for bit at many temperatures.
fn assert_same(a: &dyn MaterialModel, b: &dyn MaterialModel) {
    for t in probe_temperatures() {
        let h = a.specific_enthalpy_j_kg(t);
        let pairs = [
            (a.density_kg_m3(t), b.density_kg_m3(t)),
            (a.thermal_conductivity_w_m_k(t), b.thermal_conductivity_w_m_k(t)),
            (a.specific_heat_j_kg_k(t), b.specific_heat_j_kg_k(t)),
            (a.dynamic_viscosity_pa_s(t), b.dynamic_viscosity_pa_s(t)),
            (a.surface_tension_n_m(t), b.surface_tension_n_m(t)),
            (a.surface_tension_gradient_n_m_k(t), b.surface_tension_gradient_n_m_k(t)),
            (a.youngs_modulus_pa(t), b.youngs_modulus_pa(t)),
            (h, b.specific_enthalpy_j_kg(t)),
            (a.temperature_k(h), b.temperature_k(h)),
            (a.liquid_fraction(h), b.liquid_fraction(h)),
            (a.recoil_pressure_pa(t), b.recoil_pressure_pa(t)),
            (a.evaporation_heat_flux_w_m2(t), b.evaporation_heat_flux_w_m2(t)),
        ];
        for (i, (x, y)) in pairs.iter().enumerate() {
            assert_eq!(x.to_bits(), y.to_bits(), "property {i} differs at {t} K: {x} vs {y}");
        }
    }
    for w in [1.03e-6, 1.05e-6, 1.07e-6] {
        for s in [OpticalState::Solid, OpticalState::Liquid] {
            assert_eq!(a.refractive_index(w, s), b.refractive_index(w, s));
        }
    }
}

#[test]
fn toml_file_behaves_exactly_like_the_same_data_built_in_code() {
    let from_file = materials::parse_material_toml(EXAMPLE, "example_alloy.toml").unwrap();
    let in_code = MaterialData {
        name: "ExampleAlSi10".into(),
        source: "illustrative values only".into(),
        molar_mass_kg_mol: 0.02709,
        solidus_k: 830.0,
        liquidus_k: 870.0,
        boiling_k: 2700.0,
        latent_heat_fusion_j_kg: 4.2e5,
        latent_heat_evaporation_j_kg: 1.09e7,
        density_kg_m3: Curve::table(vec![[293.0, 2680.0], [830.0, 2590.0], [870.0, 2420.0], [2700.0, 1900.0]]),
        thermal_conductivity_w_m_k: Curve::table(vec![[293.0, 150.0], [830.0, 140.0], [870.0, 70.0]]),
        specific_heat_j_kg_k: Curve::table(vec![[293.0, 880.0], [830.0, 1050.0], [870.0, 1170.0]]),
        dynamic_viscosity_pa_s: Curve::Constant(1.3e-3),
        surface_tension_n_m: Curve::table(vec![[870.0, 0.85], [2700.0, 0.4]]),
        surface_tension_gradient_n_m_k: None,
        youngs_modulus_pa: Curve::Constant(7.0e10),
        poisson_ratio: 0.33,
        recoil_coefficient: 0.54,
        evaporation_flux_factor: 0.82,
        optics: materials::OpticalData {
            solid_nk: vec![[1.03e-6, 1.40, 9.85], [1.07e-6, 1.37, 10.31]],
            liquid_nk: vec![[1.03e-6, 3.03, 10.96], [1.07e-6, 3.23, 11.31]],
            fixed_absorptance: None,
        },
    };
    assert_eq!(from_file.data(), &in_code);
    let built = Material::new(in_code, "code").unwrap();
    assert_same(&from_file, &built);
}

#[test]
fn builtins_survive_a_toml_round_trip() {
    for m in [builtin::aluminium(), builtin::almg3(), builtin::ti6al4v()] {
        let text = materials::to_toml(m.data());
        let back = materials::parse_material_toml(&text, "round trip").unwrap();
        assert_eq!(back.data(), m.data());
        assert_same(&m, &back);
    }
}

fn with(line_from: &str, line_to: &str) -> Result<Material, MaterialError> {
    assert!(EXAMPLE.contains(line_from), "test setup: `{line_from}` not in the example");
    materials::parse_material_toml(&EXAMPLE.replacen(line_from, line_to, 1), "bad.toml")
}

#[test]
fn missing_field_is_named() {
    let e = with("latent_heat_fusion_j_kg = 4.2e5\n", "").unwrap_err();
    assert!(matches!(&e, MaterialError::MissingField { field, .. } if field == "latent_heat_fusion_j_kg"), "{e}");
    assert!(e.to_string().contains("bad.toml") && e.to_string().contains("latent_heat_fusion_j_kg"));
}

#[test]
fn unknown_key_is_rejected() {
    let e = with("poisson_ratio = 0.33", "poisson_ratio = 0.33\nyoungs_modulus = 1.0").unwrap_err();
    assert!(matches!(e, MaterialError::Syntax { .. }), "{e}");
    assert!(e.to_string().contains("youngs_modulus"), "{e}");
}

#[test]
fn unsorted_table_is_rejected_with_row() {
    let e = with("[830.0, 140.0], [870.0, 70.0]", "[870.0, 140.0], [830.0, 70.0]").unwrap_err();
    match &e {
        MaterialError::BadTable { field, row, .. } => {
            assert_eq!(field, "thermal_conductivity_w_m_k");
            assert_eq!(*row, 2);
        }
        other => panic!("wrong error: {other}"),
    }
    let dup = with("[830.0, 1050.0]", "[293.0, 1050.0]").unwrap_err();
    assert!(matches!(&dup, MaterialError::BadTable { field, .. } if field == "specific_heat_j_kg_k"), "{dup}");
}

#[test]
fn non_positive_properties_are_rejected() {
    for (from, to, field) in [
        ("[293.0, 150.0]", "[293.0, -150.0]", "thermal_conductivity_w_m_k"),
        ("[293.0, 2680.0]", "[293.0, 0.0]", "density_kg_m3"),
        ("[293.0, 880.0]", "[293.0, -1.0]", "specific_heat_j_kg_k"),
        ("dynamic_viscosity_pa_s = 1.3e-3", "dynamic_viscosity_pa_s = 0.0", "dynamic_viscosity_pa_s"),
        ("molar_mass_kg_mol = 0.02709", "molar_mass_kg_mol = -0.02709", "molar_mass_kg_mol"),
    ] {
        let e = with(from, to).unwrap_err();
        assert!(matches!(&e, MaterialError::NonPositive { field: f, .. } if f == field), "{field}: {e}");
        assert!(e.to_string().contains(field));
    }
}

#[test]
fn temperature_order_is_checked() {
    let e = with("solidus_k = 830.0", "solidus_k = 900.0").unwrap_err();
    assert!(matches!(e, MaterialError::TemperatureOrder { .. }), "{e}");
    let e = with("boiling_k = 2700.0", "boiling_k = 860.0").unwrap_err();
    assert!(matches!(e, MaterialError::TemperatureOrder { .. }), "{e}");
    let e = with("solidus_k = 830.0", "solidus_k = 870.0").unwrap_err();
    assert!(e.to_string().contains("small interval"), "congruent melting gets a hint: {e}");
}

#[test]
fn nan_is_rejected() {
    let e = with("latent_heat_evaporation_j_kg = 1.09e7", "latent_heat_evaporation_j_kg = nan").unwrap_err();
    assert!(matches!(&e, MaterialError::NotFinite { field, .. } if field == "latent_heat_evaporation_j_kg"), "{e}");
    let e = with("[870.0, 1170.0]", "[870.0, nan]").unwrap_err();
    assert!(matches!(&e, MaterialError::NotFinite { field, at_k: Some(t), .. } if field == "specific_heat_j_kg_k" && *t == 870.0), "{e}");
}

#[test]
fn out_of_range_values_are_rejected() {
    let e = with("# fixed_absorptance = 0.3", "fixed_absorptance = 1.3").unwrap_err();
    assert!(matches!(&e, MaterialError::OutOfRange { field, .. } if field == "optics.fixed_absorptance"), "{e}");
    let e = with("poisson_ratio = 0.33", "poisson_ratio = 0.7").unwrap_err();
    assert!(matches!(&e, MaterialError::OutOfRange { field, .. } if field == "poisson_ratio"), "{e}");
    let e = with("[1.03e-6, 1.40, 9.85]", "[1030.0, 1.40, 9.85]").unwrap_err();
    assert!(e.to_string().contains("metres"), "{e}");
}

#[test]
fn syntax_error_names_the_line() {
    let e = materials::parse_material_toml("name = \"x\"\nsolidus_k = = 3\n", "broken.toml").unwrap_err();
    assert!(matches!(e, MaterialError::Syntax { .. }));
    assert!(e.to_string().contains("broken.toml") && e.to_string().contains("line 2"), "{e}");
}

#[test]
fn unknown_material_lists_the_known_ones() {
    let reg = MaterialRegistry::with_builtins();
    let e = reg.get("Steel316L").unwrap_err();
    assert!(matches!(e, MaterialError::UnknownMaterial { .. }));
    let msg = e.to_string();
    assert!(msg.contains("Steel316L") && msg.contains("Al") && msg.contains("AlMg3") && msg.contains("Ti6Al4V"), "{msg}");
}

#[test]
fn registry_resolves_names_aliases_and_files() {
    let reg = MaterialRegistry::with_builtins();
    assert_eq!(reg.get("ti64").unwrap().name(), "Ti6Al4V");
    assert_eq!(reg.get("aluminium").unwrap().name(), "Al");
    let spec: MaterialSpec =
        toml::from_str::<toml::Table>("m = { file = \"materials/example_alloy.toml\" }").unwrap()["m"].clone().try_into().unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases");
    assert_eq!(reg.resolve(&spec, &dir).unwrap().name(), "ExampleAlSi10");
    let missing = MaterialSpec::File { file: "nope.toml".into() };
    assert!(matches!(reg.resolve(&missing, &dir).unwrap_err(), MaterialError::Io { .. }));
    let mut reg2 = reg.clone();
    assert!(matches!(reg2.register(std::sync::Arc::new(builtin::aluminium())).unwrap_err(), MaterialError::DuplicateName { .. }));
}
