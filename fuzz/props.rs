//! The properties of the fuzz targets, shared by `fuzz/fuzz_targets/*.rs` (libFuzzer, run with
//! `cargo fuzz`) and `crates/arrc-sim/tests/sim/fuzz_props.rs` (proptest, plain `cargo test` on
//! stable). Each function panics when its property fails; an `Err` from the code under test is
//! fine as long as it is typed and its message is one bounded line.

use arrc_core::basis::motor_regressor;
use arrc_core::{
    Arc, ArcParams, Arrc, ArrcParams, BaselineParams, DtrcLoop, DtrcParams, FirstOrderArrc,
    FirstOrderArrcParams, FirstOrderInput, MotorInput, Status,
};
use arrc_sim::{apply_override, ControllerKind, Scenario};

/// Longest error message accepted, in characters (one_line keeps 500 characters plus its
/// elision note, the parse error adds a location and a key). The messages are cut by
/// characters, so a message of non-ASCII text may hold up to 4 bytes a character.
pub const MAX_MESSAGE: usize = 1200;

/// An error's message is one line of bounded length.
pub fn one_bounded_line(e: &(impl std::fmt::Display + std::fmt::Debug)) {
    let m = e.to_string();
    assert!(!m.is_empty(), "empty message for {e:?}");
    let chars = m.chars().count();
    assert!(
        chars <= MAX_MESSAGE,
        "message of {chars} characters: {}",
        m.chars().take(200).collect::<String>()
    );
    assert!(
        !m.contains('\n') && !m.contains('\r'),
        "multi-line message: {m:?}"
    );
}

/// **Scenario loader, TOML text.** For any text: `Scenario::from_toml_str` does not panic; an
/// error is a one-line message; a scenario it accepts validates, and its TOML reads back to an
/// equal scenario.
pub fn scenario_toml(text: &str) {
    match Scenario::from_toml_str(text) {
        Ok(s) => {
            s.validate()
                .unwrap_or_else(|e| panic!("accepted but invalid: {e}"));
            let back = s
                .to_toml_string()
                .unwrap_or_else(|e| panic!("accepted but not serialisable: {e}"));
            let again = Scenario::from_toml_str(&back)
                .unwrap_or_else(|e| panic!("its own TOML is refused: {e}\n{back}"));
            assert_eq!(again, s, "TOML round trip differs");
        }
        Err(e) => one_bounded_line(&e),
    }
}

/// The value of a `--set KEY=VALUE` as the CLI reads it: a TOML value, else a string.
pub fn set_value(v: &str) -> toml::Value {
    format!("v = {v}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(v.to_string()))
}

/// **Scenario loader, `--set`.** For any preset, controller and `KEY=VALUE` lines:
/// `apply_override` does not panic; an error is one line and leaves the scenario unchanged; after
/// every accepted override the scenario still validates.
pub fn scenario_set(preset: usize, controller: usize, lines: &str) {
    let names = Scenario::preset_names();
    let Some(name) = names.get(preset % names.len()) else {
        return;
    };
    let Ok(mut s) = Scenario::preset(name) else {
        panic!("preset {name} refused");
    };
    let kind = ControllerKind::ALL[controller % ControllerKind::ALL.len()];
    for line in lines.lines().take(8) {
        let Some((k, v)) = line.split_once('=') else {
            continue;
        };
        let before = s.clone();
        match apply_override(&mut s, kind, k.trim(), set_value(v)) {
            Ok(()) => s
                .validate()
                .unwrap_or_else(|e| panic!("override {line:?} accepted but invalid: {e}")),
            Err(e) => {
                one_bounded_line(&e);
                assert_eq!(s, before, "a refused override changed the scenario");
            }
        }
    }
}

/// **Sweep spec.** For any text: `SweepSpec::from_toml_str` and `Sweep::from_spec` (no file,
/// so a `scenario` path is refused unless it names a preset) do not panic; an error is one
/// bounded line; a sweep they accept has between 1 and `MAX_RUNS` runs, one key per value list,
/// every run's point (first, last and a few between) with one value per key and a seed from the
/// seeds, and no point past the end.
pub fn sweep_spec(text: &str) {
    use arrc_sim::sweep::{Sweep, SweepSpec, MAX_RUNS};
    let spec = match SweepSpec::from_toml_str(text, None) {
        Ok(s) => s,
        Err(e) => return one_bounded_line(&e),
    };
    let sweep = match Sweep::from_spec(&spec, None) {
        Ok(s) => s,
        Err(e) => return one_bounded_line(&e),
    };
    let n = sweep.len();
    assert!((1..=MAX_RUNS).contains(&n), "{n} runs");
    assert_eq!(sweep.keys().len(), sweep.values().len());
    for run in [0, 1, n / 2, n.saturating_sub(1)] {
        if run >= n {
            continue;
        }
        let Some((values, seed)) = sweep.point(run) else {
            panic!("no point for run {run} of {n}");
        };
        assert_eq!(values.len(), sweep.keys().len());
        assert!(sweep.seeds().contains(&seed), "seed {seed} of run {run}");
    }
    assert!(sweep.point(n).is_none(), "a point past the end");
}

/// **MCAP reader.** For any bytes: `arrc_mcap::read_log_bytes` (default limits, read in
/// place, no file) does not panic and either decodes or returns a typed one-line error; its
/// metadata-only pass agrees on whether the log is valid when the columns are.
pub fn mcap_read(bytes: &[u8]) {
    let options = arrc_mcap::ReadOptions::default();
    match arrc_mcap::read_log_bytes(bytes, &options) {
        Ok(log) => {
            for t in log.topics.values() {
                let _ = t.len();
            }
            match arrc_mcap::read_metadata_bytes(bytes, &options.limits) {
                Ok(meta) => assert_eq!(meta, log.metadata, "metadata passes disagree"),
                Err(e) => panic!("read_log accepted, read_metadata refused: {e}"),
            }
        }
        Err(e) => one_bounded_line(&e),
    }
}

/// Six f64 per sample from raw bytes (any bit pattern: NaN, ±∞, subnormals, 1e300), at most
/// 512 samples.
pub fn samples_from_bytes(bytes: &[u8]) -> Vec<[f64; 6]> {
    bytes
        .chunks_exact(48)
        .take(512)
        .map(|c| {
            let mut r = [0.0; 6];
            for (x, b) in r.iter_mut().zip(c.chunks_exact(8)) {
                let mut a = [0u8; 8];
                a.copy_from_slice(b);
                *x = f64::from_le_bytes(a);
            }
            r
        })
        .collect()
}

macro_rules! controller_case {
    ($name:ident, $t:ty) => {
        /// **Controller `step`** (this precision): for any sequence of inputs, ARC, ARRC, DTRC
        /// (with its PD) and first-order ARRC do not panic; a sample with a non-finite input is
        /// held (`HeldNonFinite`, `u = 0`); any other sample (`Ok`, `Saturated`, `Rejected`) has
        /// a finite `u`, within ±10 V for a DTRC limited to 10 V with `v_max`; ARC's θ̂ and
        /// ARRC's φ̂ memory stay finite and inside [min, max]; DTRC's memory stays finite; a
        /// calm sample afterwards is `Ok`.
        pub fn $name(seq: &[[f64; 6]]) {
            let cast = |x: f64| x as $t;
            let motor = |r: &[f64; 6]| MotorInput::<$t> {
                t: cast(r[0]),
                y: cast(r[1]),
                v: cast(r[2]),
                y_d: cast(r[3]),
                v_d: cast(r[4]),
                a_d: cast(r[5]),
            };
            let calm = MotorInput::<$t> {
                t: 0.01,
                y: 1e-3,
                v: 0.0,
                y_d: 0.0,
                v_d: 0.0,
                a_d: 0.0,
            };
            let Ok(mut arc) = Arc::new(
                ArcParams::<$t, 4>::default(),
                motor_regressor(cast(2.0 * core::f64::consts::PI)),
            ) else {
                panic!("default ARC refused");
            };
            let ap = *arc.params();
            let Ok(mut arrc) = Arrc::new(
                ArrcParams::<$t> {
                    decimation: 2,
                    ..ArrcParams::default()
                },
                [0.0 as $t; 7],
            ) else {
                panic!("ARRC refused");
            };
            let rp = *arrc.params();
            let Ok(mut dtrc) = DtrcLoop::new(
                BaselineParams::<$t>::default(),
                DtrcParams::default(),
                [0.0 as $t; 10],
            ) else {
                panic!("DTRC refused");
            };
            // Limited and guarded: |u| <= 10 always, and a rejected sample repeats a finite u.
            let Ok(mut dtrc_g) = DtrcLoop::new(
                BaselineParams::<$t>::default(),
                DtrcParams::<$t> {
                    u_max: Some(10.0),
                    v_max: Some(1.0),
                    ..DtrcParams::default()
                },
                [0.0 as $t; 10],
            ) else {
                panic!("guarded DTRC refused");
            };
            let Ok(mut fo) = FirstOrderArrc::new(
                FirstOrderArrcParams::<$t> {
                    k_s1: 10.0,
                    epsilon: 1.0,
                    gamma: 5.0,
                    phi_min: -1.0,
                    phi_max: 1.0,
                    phi_hat0: 0.0,
                    d_max: 0.0,
                    h: None,
                    decimation: 1,
                    ..FirstOrderArrcParams::default()
                },
                [0.0 as $t; 5],
            ) else {
                panic!("first-order ARRC refused");
            };
            let fp = *fo.params();
            for r in seq {
                let i = motor(r);
                let finite = i.is_finite();
                for (u, status) in [
                    {
                        let o = arc.step(&i);
                        (o.u, o.status)
                    },
                    {
                        let o = arrc.step(&i);
                        (o.u, o.status)
                    },
                    {
                        let o = dtrc.step(&i);
                        (o.u, o.status)
                    },
                    {
                        let o = dtrc_g.step(&i);
                        assert!(o.u.abs() <= 10.0, "guarded DTRC: u = {}", o.u);
                        (o.u, o.status)
                    },
                ] {
                    if !finite {
                        assert_eq!(status, Status::HeldNonFinite, "{i:?}");
                    }
                    match status {
                        Status::HeldNonFinite => assert_eq!(u, 0.0),
                        _ => assert!(u.is_finite(), "u = {u} for {i:?}"),
                    }
                }
                let th = arc.theta_hat();
                for k in 0..4 {
                    let (x, lo, hi) = (th[k], ap.theta_min[k], ap.theta_max[k]);
                    assert!(x.is_finite() && x >= lo && x <= hi, "theta_hat[{k}] = {x}");
                }
                assert!(arrc
                    .memory()
                    .values()
                    .iter()
                    .all(|&v| v.is_finite() && v >= rp.phi_min && v <= rp.phi_max));
                assert!(dtrc.dtrc().history().iter().all(|v| v.is_finite()));
                assert!(dtrc_g.dtrc().history().iter().all(|v| v.is_finite()));
                let fi = FirstOrderInput::<$t> {
                    t: cast(r[0]),
                    x: cast(r[1]),
                    x_d: cast(r[2]),
                    x_d_dot: cast(r[3]),
                };
                let o = fo.step(&fi);
                if !fi.is_finite() {
                    assert_eq!(o.status, Status::HeldNonFinite);
                }
                assert!(fo
                    .memory()
                    .values()
                    .iter()
                    .all(|&v| v.is_finite() && v >= fp.phi_min && v <= fp.phi_max));
            }
            assert_eq!(arc.step(&calm).status, Status::Ok);
            assert_eq!(arrc.step(&calm).status, Status::Ok);
        }
    };
}

controller_case!(controllers_f64, f64);
controller_case!(controllers_f32, f32);
