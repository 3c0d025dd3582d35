//! The `serde` feature: every parameter struct reads from JSON over its `Default`, refuses
//! unknown fields and wrong vector lengths with a message that says what was expected, writes
//! vectors as flat lists, and leaves the loop's sample time out.
//!
//! Run with `cargo test -p arrc-core --features serde --test it serde_params`.

use arrc_core::basis::{motor_regressor, MotorBasisParams, SignKind, VelocitySource};
use arrc_core::{
    ArcParams, ArrcParams, BaselineParams, DtrcParams, FirstOrderArcParams, FirstOrderArrcParams,
};
use serde::{de::DeserializeOwned, Serialize};
use serde_json::{json, Value};

fn from<P: DeserializeOwned>(v: Value) -> Result<P, String> {
    serde_json::from_value(v).map_err(|e| e.to_string())
}

/// Default → JSON → back is the identity (`ts` included: it comes back as the default).
fn roundtrip<P: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug + Default>() -> Value {
    let p = P::default();
    let v = serde_json::to_value(&p).unwrap();
    assert_eq!(from::<P>(v.clone()).unwrap(), p);
    v
}

#[test]
fn every_params_struct_round_trips_its_default() {
    roundtrip::<ArcParams<f64, 4>>();
    roundtrip::<ArcParams<f32, 4>>();
    roundtrip::<FirstOrderArcParams<f64, 11>>();
    roundtrip::<ArrcParams<f64>>();
    roundtrip::<FirstOrderArrcParams<f64>>();
    roundtrip::<DtrcParams<f64>>();
    roundtrip::<BaselineParams<f64>>();
    roundtrip::<MotorBasisParams<f64>>();
}

/// θmin, θmax, θ̂(0) and Γ are plain lists of N numbers; `ts` is not written.
#[test]
fn vectors_are_flat_lists_and_ts_is_not_written() {
    let v = roundtrip::<ArcParams<f64, 4>>();
    assert_eq!(v["theta_min"], json!([-2.0, -2.0, -2.0, 0.0]));
    assert_eq!(v["theta_max"], json!([2.0, 2.0, 2.0, 0.15]));
    assert_eq!(v["theta_hat0"], json!([0.0, 0.0, 0.0, 0.1]));
    assert_eq!(v["gamma"], json!([1000.0, 1000.0, 1000.0, 0.0]));
    assert!(v.get("ts").is_none(), "{v}");
    let v = roundtrip::<FirstOrderArcParams<f64, 11>>();
    assert_eq!(v["gamma"].as_array().map(Vec::len), Some(11));
    assert!(v.get("ts").is_none(), "{v}");
    let v = roundtrip::<BaselineParams<f64>>();
    assert!(v.get("ts").is_none(), "{v}");
}

/// A partial table fills the rest from `Default`; `ts` keeps the default for the caller to set.
#[test]
fn missing_fields_take_the_default() {
    let p: ArcParams<f64, 4> = from(json!({"k": 30.0, "gamma": [1.0, 2.0, 3.0, 4.0]})).unwrap();
    let d = ArcParams::<f64, 4>::default();
    assert_eq!(p.k, 30.0);
    assert_eq!(p.gamma.as_slice(), &[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(
        ArcParams {
            k: d.k,
            gamma: d.gamma,
            ..p
        },
        d
    );
    let p: ArrcParams<f64> = from(json!({"decimation": 1, "h": 3.5})).unwrap();
    assert_eq!((p.decimation, p.h), (1, Some(3.5)));
    assert_eq!(
        ArrcParams {
            decimation: 4,
            h: None,
            ..p
        },
        ArrcParams::default()
    );
    let p: BaselineParams<f64> = from(json!({})).unwrap();
    assert_eq!(p, BaselineParams::default());
}

/// Unknown fields are refused by name, `ts` among them (it belongs to the loop).
#[test]
fn unknown_fields_and_ts_are_refused() {
    let e = from::<ArcParams<f64, 4>>(json!({"kk": 1.0})).unwrap_err();
    assert!(e.contains("unknown field `kk`"), "{e}");
    for (name, e) in [
        (
            "arc",
            from::<ArcParams<f64, 4>>(json!({"ts": 1e-3})).unwrap_err(),
        ),
        (
            "first-order arc",
            from::<FirstOrderArcParams<f64, 3>>(json!({"ts": 1e-3})).unwrap_err(),
        ),
        (
            "baseline",
            from::<BaselineParams<f64>>(json!({"ts": 1e-3})).unwrap_err(),
        ),
    ] {
        assert!(e.contains("unknown field `ts`"), "{name}: {e}");
    }
    let e = from::<DtrcParams<f64>>(json!({"n": 100})).unwrap_err();
    assert!(e.contains("unknown field `n`"), "{e}");
    let e = from::<FirstOrderArrcParams<f64>>(json!({"l1": 1.0})).unwrap_err();
    assert!(e.contains("unknown field `l1`"), "{e}");
    let e = from::<MotorBasisParams<f64>>(json!({"harmonics": 3})).unwrap_err();
    assert!(e.contains("unknown field `harmonics`"), "{e}");
}

/// A vector of the wrong length is refused, saying how many numbers it wants and got.
#[test]
fn wrong_vector_length_is_refused_clearly() {
    let e = from::<ArcParams<f64, 4>>(json!({"gamma": [1.0, 2.0, 3.0]})).unwrap_err();
    assert!(
        e.contains("invalid length 3, expected a list of 4 numbers"),
        "{e}"
    );
    let e = from::<ArcParams<f64, 4>>(json!({"theta_min": [0.0, 0.0, 0.0, 0.0, 0.0]})).unwrap_err();
    assert!(
        e.contains("invalid length 5, expected a list of 4 numbers"),
        "{e}"
    );
    let e =
        from::<FirstOrderArcParams<f64, 11>>(json!({"gamma": [5000.0, 5000.0, 5000.0, 5000.0]}))
            .unwrap_err();
    assert!(
        e.contains("invalid length 4, expected a list of 11 numbers"),
        "{e}"
    );
    let e = from::<ArcParams<f64, 4>>(json!({"gamma": 1.0})).unwrap_err();
    assert!(e.contains("expected a list of 4 numbers"), "{e}");
    let e = from::<DtrcParams<f64>>(json!({"q": [0.5, 0.5]})).unwrap_err();
    assert!(e.contains("invalid length 2"), "{e}");
}

/// The basis settings read the lowercase names and build the regressor of (51).
#[test]
fn motor_basis_params_from_json() {
    let p: MotorBasisParams<f64> =
        from(json!({"sign": "exact", "sign_velocity": "measured", "omega": 6.0})).unwrap();
    assert_eq!(p.sign, SignKind::Exact);
    assert_eq!(p.sign_velocity, VelocitySource::Measured);
    assert_eq!(p.omega, Some(6.0));
    assert_eq!(p.sign_velocity_scale, 1e-3);
    let v = serde_json::to_value(MotorBasisParams::<f64>::default()).unwrap();
    assert_eq!(
        v,
        json!({"omega": null, "sign": "smooth", "sign_velocity": "desired", "sign_velocity_scale": 1e-3})
    );
    let e = from::<MotorBasisParams<f64>>(json!({"sign": "Exact"})).unwrap_err();
    assert!(e.contains("unknown variant `Exact`"), "{e}");
    let d: MotorBasisParams<f64> = from(json!({})).unwrap();
    assert_eq!(d.regressor(2.0), Ok(motor_regressor(2.0)));
}

/// The Q taps read and write a plain list, validated on reading.
#[test]
fn q_taps_are_a_plain_list() {
    let v = serde_json::to_value(ArrcParams::<f64>::default()).unwrap();
    assert_eq!(v["q"], json!([1.0]));
    let p: ArrcParams<f64> = from(json!({"q": [0.25, 0.5, 0.25]})).unwrap();
    assert_eq!(p.q.as_slice(), &[0.25, 0.5, 0.25]);
    assert_eq!(p.storage_len(100), 101);
    let p: FirstOrderArrcParams<f64> = from(json!({"q": [0.2, 0.2, 0.2, 0.2, 0.2]})).unwrap();
    assert_eq!(p.q.half_width(), 2);
    let e = from::<ArrcParams<f64>>(json!({"q": [0.5, 0.5]})).unwrap_err();
    assert!(e.contains("parameter `q`") && e.contains("odd"), "{e}");
    let e = from::<ArrcParams<f64>>(json!({"q": [0.3, 0.5, 0.3]})).unwrap_err();
    assert!(e.contains("sum"), "{e}");
    let e = from::<ArrcParams<f64>>(json!({"q": vec![0.01; 18]})).unwrap_err();
    assert!(e.contains("parameter `q` has 18 taps; at most 17"), "{e}");
    // The count written, not where reading stopped (Python's `ARRC(q=[1.0]*100001)`).
    let e = from::<ArrcParams<f64>>(json!({"q": vec![1.0; 100_001]})).unwrap_err();
    assert!(e.contains("parameter `q` has 100001 taps"), "{e}");
}
