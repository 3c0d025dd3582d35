//! The properties of the cargo-fuzz targets (`fuzz/props.rs`, see `fuzz/README.md`) as proptest
//! tests, so that plain `cargo test` on stable checks them too: the scenario loader (TOML text,
//! mutated presets, `--set`), the sweep spec (`sweep_spec`), the MCAP reader (random bytes, mutated real logs) and controller
//! `step` (f64 and f32, any bit pattern).

#[allow(dead_code)]
#[path = "../../../../fuzz/props.rs"]
mod props;

use arrc_sim::mcap_log::WriteOptions;
use arrc_sim::{run, ControllerKind, Hooks, RunOptions, Scenario};
use proptest::prelude::*;
use std::sync::OnceLock;

/// Specs whose keys are hundreds of non-ASCII characters: their errors are cut by characters
/// (the property's bound), and reporting one must not slice a character
/// (fuzz/seeds/sweep_spec/wide-*.toml).
#[test]
fn sweep_spec_errors_of_wide_keys_are_bounded() {
    let base = "scenario = \"tracking\"\ncontroller = \"arc\"\n";
    for text in [
        format!("{base}\"{}\" = [1]\n", "\u{fffd}".repeat(400)),
        format!("{base}[grid]\n\"{}\" = [1]\n", "\u{e9}".repeat(700)),
    ] {
        props::sweep_spec(&text);
    }
}

/// The TOML of every preset (the mutation bases).
fn preset_texts() -> &'static [String] {
    static T: OnceLock<Vec<String>> = OnceLock::new();
    T.get_or_init(|| {
        Scenario::preset_names()
            .iter()
            .map(|n| Scenario::preset(n).unwrap().to_toml_string().unwrap())
            .collect()
    })
}

/// A short real log (tracking-faults, 20 ms, ARRC: three topics).
fn real_log() -> &'static [u8] {
    static L: OnceLock<Vec<u8>> = OnceLock::new();
    L.get_or_init(|| {
        let mut s = Scenario::preset("tracking-faults").unwrap();
        s.faults = vec![arrc_sim::Fault::EncoderGlitch {
            t_s: 0.005,
            duration_s: 1e-4,
            offset_m: 1e-3,
        }];
        let opts = RunOptions {
            seed: None,
            duration_s: Some(0.02),
        };
        let r = run(&s, ControllerKind::Arrc, &opts, Hooks::default()).unwrap();
        let dir = crate::temp_dir("fuzz-props-log");
        let p = r
            .write_mcap(dir.join("real.mcap"), &WriteOptions::default())
            .unwrap();
        std::fs::read(p).unwrap()
    })
}

/// Tokens a mutation may put in place of a value or a key.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("1e300".to_string()),
        Just("-1e300".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0.0".to_string()),
        Just("0".to_string()),
        Just("9223372036854775807".to_string()),
        Just("\"encoder-glitch\"".to_string()),
        Just("[[faults]]\nkind = \"sensor-stuck\"\nt_s = 0.1\nduration_s = 0.01\n".to_string()),
        Just("[1, 2]".to_string()),
        Just("{}".to_string()),
        Just("\"\u{0}\u{feff}é\"".to_string()),
        "[ -~]{0,12}",
    ]
}

/// A preset's TOML with one of: a value replaced, a token inserted, a cut, a byte flipped.
fn mutated_toml() -> impl Strategy<Value = String> {
    (
        0..64usize,
        any::<prop::sample::Index>(),
        0..4u8,
        token(),
        any::<u8>(),
    )
        .prop_map(|(p, at, op, tok, byte)| {
            let texts = preset_texts();
            let t = &texts[p % texts.len()];
            let mut i = at.index(t.len() + 1);
            while !t.is_char_boundary(i) {
                i -= 1;
            }
            match op {
                0 => {
                    // Replace the value of the line holding i.
                    let start = t[..i].rfind('\n').map_or(0, |k| k + 1);
                    let end = t[i..].find('\n').map_or(t.len(), |k| i + k);
                    let line = &t[start..end];
                    match line.split_once('=') {
                        Some((k, _)) => format!("{}{k}= {tok}{}", &t[..start], &t[end..]),
                        None => format!("{}{tok}{}", &t[..start], &t[end..]),
                    }
                }
                1 => format!("{}{tok}{}", &t[..i], &t[i..]),
                2 => t[..i].to_string(),
                _ => {
                    let mut b = t.clone().into_bytes();
                    if let Some(x) = b.get_mut(i) {
                        *x ^= byte | 1;
                    }
                    String::from_utf8_lossy(&b).into_owned()
                }
            }
        })
}

/// A sweep spec over a preset: some of its fields, a `[set]` and a `[grid]` of keys and tokens.
fn sweep_text() -> impl Strategy<Value = String> {
    (
        0..16usize,
        0..8usize,
        proptest::option::of(token()),
        proptest::option::of(token()),
        proptest::collection::vec((set_key(), proptest::collection::vec(token(), 0..4)), 0..3),
        proptest::collection::vec((set_key(), token()), 0..2),
    )
        .prop_map(|(p, c, seeds, duration, grid, set)| {
            let names = Scenario::preset_names();
            let mut t = format!(
                "scenario = \"{}\"\ncontroller = \"{}\"\n",
                names[p % names.len()],
                ControllerKind::ALL[c % ControllerKind::ALL.len()]
            );
            if let Some(s) = seeds {
                t.push_str(&format!("seeds = {s}\n"));
            }
            if let Some(d) = duration {
                t.push_str(&format!("duration_s = {d}\n"));
            }
            t.push_str("[set]\n");
            for (k, v) in set {
                t.push_str(&format!("\"{k}\" = {v}\n"));
            }
            t.push_str("[grid]\n");
            for (k, vs) in grid {
                t.push_str(&format!("\"{k}\" = [{}]\n", vs.join(", ")));
            }
            t
        })
}

fn set_key() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("plant.mass".to_string()),
        Just("plant__payload_mass".to_string()),
        Just("duration_s".to_string()),
        Just("sample_rate_hz".to_string()),
        Just("period_s".to_string()),
        Just("faults".to_string()),
        Just("faults.0.t_s".to_string()),
        Just("reference.kind".to_string()),
        Just("controller.arc.gamma".to_string()),
        Just("gamma".to_string()),
        Just("decimation".to_string()),
        Just("sensors.velocity_window".to_string()),
        Just("disturbances".to_string()),
        "[a-z_.]{0,20}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn scenario_toml_of_arbitrary_text(text in "(?s).{0,200}") {
        props::scenario_toml(&text);
    }

    #[test]
    fn scenario_toml_of_mutated_presets(text in mutated_toml()) {
        props::scenario_toml(&text);
    }

    #[test]
    fn sweep_spec_of_mutated_specs(spec in sweep_text()) {
        props::sweep_spec(&spec);
    }

    #[test]
    fn sweep_spec_of_arbitrary_text(text in "(?s).{0,200}") {
        props::sweep_spec(&text);
    }

    #[test]
    fn scenario_set_of_arbitrary_overrides(
        preset in 0..16usize,
        controller in 0..8usize,
        sets in proptest::collection::vec((set_key(), token()), 1..4),
    ) {
        let lines: Vec<String> = sets.iter().map(|(k, v)| format!("{k}={v}")).collect();
        props::scenario_set(preset, controller, &lines.join("\n"));
    }

    #[test]
    fn mcap_read_of_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        props::mcap_read(&bytes);
    }

    #[test]
    fn mcap_read_of_mutated_logs(
        at in any::<prop::sample::Index>(),
        cut in any::<bool>(),
        flip in 1..=255u8,
    ) {
        let mut b = real_log().to_vec();
        let i = at.index(b.len());
        if cut {
            b.truncate(i);
        } else {
            b[i] ^= flip;
        }
        props::mcap_read(&b);
    }

    #[test]
    fn controller_step_of_arbitrary_bits(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let seq = props::samples_from_bytes(&bytes);
        props::controllers_f64(&seq);
        props::controllers_f32(&seq);
    }

    #[test]
    fn controller_step_of_adversarial_values(
        seq in proptest::collection::vec(proptest::array::uniform6(prop_oneof![
            4 => -1.0..1.0_f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(1e300),
            1 => Just(-f64::MAX),
            1 => Just(2147.48),
        ]), 1..64),
    ) {
        props::controllers_f64(&seq);
        props::controllers_f32(&seq);
    }
}

#[test]
fn the_shared_properties_hold_on_the_committed_seeds() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/seeds");
    let mut n = 0;
    for (target, f) in [
        ("scenario_toml", props_toml as fn(&[u8])),
        ("scenario_set", props_set),
        ("mcap_read", props::mcap_read),
        ("controller_step", props_step),
    ] {
        for e in std::fs::read_dir(root.join(target)).unwrap() {
            f(&std::fs::read(e.unwrap().path()).unwrap());
            n += 1;
        }
    }
    assert!(n >= 12, "{n} seeds");
}

fn props_toml(d: &[u8]) {
    props::scenario_toml(&String::from_utf8_lossy(d));
}

fn props_set(d: &[u8]) {
    if let [p, c, rest @ ..] = d {
        props::scenario_set(
            usize::from(*p),
            usize::from(*c),
            &String::from_utf8_lossy(rest),
        );
    }
}

fn props_step(d: &[u8]) {
    let seq = props::samples_from_bytes(d);
    props::controllers_f64(&seq);
    props::controllers_f32(&seq);
}
