use arrc_sim::{Reference, Scenario, SimError, System};

#[test]
fn every_preset_validates_and_builds() {
    assert_eq!(Scenario::preset_names().len(), 8);
    for name in Scenario::preset_names() {
        let s = Scenario::preset(name).unwrap();
        assert_eq!(&s.name, name);
        s.validate().unwrap();
        s.build_sensors().unwrap();
        s.build_disturbances().unwrap();
        match s.system {
            System::Motor => drop(s.build_plant().unwrap()),
            System::FirstOrder => drop(s.build_first_order().unwrap()),
        }
        assert!(s.metrics_period() > 0.0);
        assert!(s.samples() > 0);
    }
}

#[test]
fn preset_values() {
    let r = Scenario::preset("regulation").unwrap();
    assert_eq!(r.reference, Reference::Constant { value: 0.0 });
    assert_eq!(r.metrics_period(), 0.01);
    assert_eq!(r.samples(), 3000);
    let t = Scenario::preset("tracking").unwrap();
    assert_eq!(t.metrics_period(), 1.0);
    assert_eq!(t.samples(), 50_000);
    assert_eq!(t.sample_rate_hz, 10_000.0);
    let p = Scenario::preset("tracking-payload").unwrap();
    assert!((p.plant.total_mass() - 0.125).abs() < 1e-15);
    assert_eq!(Scenario::preset("tracking-step").unwrap().samples(), 60_000);
    let n = Scenario::preset("noise").unwrap();
    assert!(n.sensors.position_noise_std > 0.0 && n.sensors.velocity_noise_std > 0.0);
    let f = Scenario::preset("first-order").unwrap();
    assert_eq!(f.system, System::FirstOrder);
    assert_eq!(f.reference.period(), Some(1.0));
}

#[test]
fn unknown_preset_lists_the_names() {
    let err = Scenario::preset("nope").unwrap_err();
    assert!(matches!(err, SimError::UnknownPreset { .. }));
    let msg = err.to_string();
    assert!(
        msg.contains("nope") && msg.contains("tracking-payload"),
        "{msg}"
    );
}

#[test]
fn toml_round_trip_of_every_preset() {
    for name in Scenario::preset_names() {
        let s = Scenario::preset(name).unwrap();
        let text = s.to_toml_string().unwrap();
        let back = Scenario::from_toml_str(&text).unwrap();
        assert_eq!(s, back, "{name}:\n{text}");
    }
}

#[test]
fn example_file_equals_the_tracking_preset() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenarios/tracking.toml"
    );
    let s = Scenario::from_file(path).unwrap();
    assert_eq!(s, Scenario::preset("tracking").unwrap());
}

#[test]
fn minimal_file_uses_defaults() {
    let s = Scenario::from_toml_str(
        r#"
        name = "mini"
        duration_s = 1.0
        [reference]
        kind = "cosine"
        [[disturbances]]
        kind = "step"
        amplitude = 0.5
        time = 0.5
        "#,
    )
    .unwrap();
    assert_eq!(s.reference, Reference::default());
    assert_eq!(s.plant, arrc_sim::PlantParams::default());
    assert_eq!(s.sample_rate_hz, 10_000.0);
}

fn refused(text: &str) -> String {
    Scenario::from_toml_str(text).unwrap_err().to_string()
}

const HEAD: &str = "name = \"x\"\n";
const REF: &str = "[reference]\nkind = \"cosine\"\n";

#[test]
fn unknown_field_is_refused_with_its_name() {
    let msg = refused(&format!("{HEAD}duration_s = 1.0\ncolour = 3\n{REF}"));
    assert!(
        msg.contains("colour") && msg.contains("unknown field"),
        "{msg}"
    );
    let msg = refused(&format!(
        "{HEAD}duration_s = 1.0\n{REF}[plant]\nmas = 0.1\n"
    ));
    assert!(msg.contains("mas") && msg.contains("mass"), "{msg}");
    let msg = refused(&format!("{HEAD}duration_s = 1.0\n{REF}amplitud = 0.1\n"));
    assert!(msg.contains("amplitud"), "{msg}");
}

#[test]
fn negative_duration_is_refused() {
    let msg = refused(&format!("{HEAD}duration_s = -1.0\n{REF}"));
    assert!(msg.contains("duration_s") && msg.contains("> 0"), "{msg}");
}

#[test]
fn unknown_reference_kind_lists_the_kinds() {
    let msg = refused(&format!(
        "{HEAD}duration_s = 1.0\n[reference]\nkind = \"ramp\"\n"
    ));
    assert!(
        msg.contains("ramp") && msg.contains("constant") && msg.contains("cosine"),
        "{msg}"
    );
    assert!(msg.contains("reference"), "{msg}");
}

#[test]
fn unknown_disturbance_kind_lists_the_kinds() {
    let msg = refused(&format!(
        "{HEAD}duration_s = 1.0\n{REF}[[disturbances]]\nkind = \"chirp\"\n"
    ));
    assert!(
        msg.contains("chirp") && msg.contains("sine") && msg.contains("noise"),
        "{msg}"
    );
}

#[test]
fn out_of_range_values_name_their_field() {
    let cases = [
        ("[plant]\nsubsteps = 0\n", "plant.substeps"),
        ("[plant]\nmass = -0.1\n", "plant.mass"),
        (
            "[sensors]\nposition_noise_std = -1e-6\n",
            "sensors.position_noise_std",
        ),
        (
            "[[disturbances]]\nkind = \"noise\"\nstd = -1.0\ncutoff_hz = 10.0\n",
            "disturbances[0].std",
        ),
    ];
    for (extra, field) in cases {
        let msg = refused(&format!("{HEAD}duration_s = 1.0\n{REF}{extra}"));
        assert!(msg.contains(field), "{msg} should name {field}");
    }
    let msg = refused(&format!(
        "{HEAD}duration_s = 1.0\nsample_rate_hz = 0.0\n{REF}"
    ));
    assert!(msg.contains("sample_rate_hz"), "{msg}");
    let msg = refused(&format!(
        "{HEAD}duration_s = 1.0\n[reference]\nkind = \"constant\"\n"
    ));
    assert!(msg.contains("period_s"), "{msg}");
    let msg = refused(&format!("{HEAD}duration_s = \"long\"\n{REF}"));
    assert!(msg.contains("duration_s"), "{msg}");
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let msg = Scenario::from_file("/no/such/scenario.toml")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("/no/such/scenario.toml"), "{msg}");
}

#[test]
fn sample_times_do_not_drift() {
    let s = Scenario::preset("tracking").unwrap();
    assert_eq!(s.time(40_000), 4.0);
    assert_eq!(s.time(10_000_000), 1000.0);
}

#[test]
#[ignore = "prints the refusal messages for a look"]
fn show_messages() {
    for text in [
        format!("{HEAD}duration_s = 1.0\ncolour = 3\n{REF}"),
        format!("{HEAD}duration_s = 1.0\n[reference]\nkind = \"ramp\"\n"),
        format!("{HEAD}duration_s = -1.0\n{REF}"),
        format!("{HEAD}duration_s = 1.0\n{REF}[plant]\nmas = 0.1\n"),
        format!(
            "{HEAD}duration_s = 1.0\n{REF}[[disturbances]]\nkind = \"step\"\namplitude = 1.0\n"
        ),
        format!("{HEAD}duration_s = 1.0\n{REF}[plant]\nsubsteps = 1\n"),
    ] {
        println!("{}\n---", refused(&text));
    }
}

#[test]
fn implausible_values_are_refused_with_their_range() {
    let cases: &[(&str, &str, &str)] = &[
        ("plant.mass", "1e300", "(0, 1000] V·s²/m"),
        ("plant.payload_mass", "2e3", "[0, 1000] V·s²/m"),
        ("plant.saturation", "1e9", "(0, 1000] V"),
        ("plant.initial_position", "1e300", "[-10, 10] m"),
        ("sensors.velocity_noise_std", "1e3", "[0, 10] m/s"),
        ("reference.amplitude", "1e6", "[-10, 10] m"),
        ("reference.period", "1e-9", "[1e-4, 1e6] s"),
        ("disturbances[0].amplitude", "1e300", "[-1000, 1000] V"),
        ("sample_rate_hz", "1e8", "[1, 1e7] Hz"),
        ("first_order.initial_state", "-1e9", "[-1000, 1000] 1"),
    ];
    for &(key, value, range) in cases {
        let mut s = Scenario::preset("regulation").unwrap();
        if key.starts_with("first_order") {
            s = Scenario::preset("first-order").unwrap();
        }
        if key.starts_with("reference") {
            s = Scenario::preset("tracking").unwrap();
        }
        let path = key.replace("[0]", "");
        let v: toml::Value = format!("v = {value}").parse::<toml::Table>().unwrap()["v"].clone();
        let err = if path.starts_with("disturbances") {
            s.disturbances[0] = arrc_sim::Disturbance::Sine {
                amplitude: value.parse().unwrap(),
                frequency_hz: 100.0,
                phase: 0.0,
            };
            s.validate().unwrap_err()
        } else {
            arrc_sim::apply_override(&mut s, arrc_sim::ControllerKind::Arc, &path, v).unwrap_err()
        };
        let msg = err.to_string();
        assert!(
            msg.contains(&format!("`{key}`")) && msg.contains(range),
            "{key}: {msg}"
        );
        assert!(msg.len() < 200, "{msg}");
    }
    // Too many metrics periods for the run: 1 s at 10 kHz with 2-sample periods is fine, a
    // 1e6 s run of them is not.
    let mut s = Scenario::preset("regulation").unwrap();
    s.period_s = Some(2e-4);
    s.validate().unwrap();
    s.duration_s = 1e6;
    let msg = s.validate().unwrap_err().to_string();
    assert!(msg.contains("period_s") && msg.contains("periods"), "{msg}");
}
