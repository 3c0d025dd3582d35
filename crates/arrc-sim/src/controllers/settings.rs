//! Reading a controller's settings from a `[controller.<name>]` table, over its defaults.
//!
//! A controller's settings are the arrc-core parameter struct itself (serde, behind arrc-core's
//! `serde` feature), or [`Flat`] of two such structs when a controller needs more than one (ARC:
//! `ArcParams` and `MotorBasisParams`). Nothing here names a parameter: the names, their
//! defaults and their documentation are the core structs', and every view (TOML, `--set`,
//! Python keywords, `defaults()`) is derived from them through serde.

use std::collections::BTreeSet;

use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};

use crate::error::{Result, SimError};

/// The field names of `T` (the keys of `T::default()` serialised; `None` fields included).
pub fn field_names<T: Serialize + Default>() -> Vec<String> {
    keys_of(&T::default())
}

/// The keys of `value` serialised (a struct's field names; `None` fields included).
pub fn keys_of<T: Serialize>(value: &T) -> Vec<String> {
    match serde_json::to_value(value) {
        Ok(Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// Two settings structs read from one flat table: each key goes to the struct that has a field
/// of that name (`A` first); a key neither has is refused with every allowed name.
///
/// (serde's `#[serde(flatten)]` cannot be combined with `deny_unknown_fields`, which is why this
/// exists.)
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Flat<A, B>(pub A, pub B);

impl<A: Serialize, B: Serialize> Serialize for Flat<A, B> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        let mut out = Map::new();
        for part in [serde_json::to_value(&self.0), serde_json::to_value(&self.1)] {
            match part.map_err(S::Error::custom)? {
                Value::Object(m) => out.extend(m),
                _ => return Err(S::Error::custom("settings must be structs")),
            }
        }
        Value::Object(out).serialize(s)
    }
}

impl<'de, A, B> Deserialize<'de> for Flat<A, B>
where
    A: DeserializeOwned + Serialize + Default,
    B: DeserializeOwned + Serialize + Default,
{
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let map = Map::<String, Value>::deserialize(d)?;
        let a_names: BTreeSet<String> = field_names::<A>().into_iter().collect();
        let b_names: BTreeSet<String> = field_names::<B>().into_iter().collect();
        let (mut a, mut b) = (Map::new(), Map::new());
        for (k, v) in map {
            if a_names.contains(&k) {
                a.insert(k, v);
            } else if b_names.contains(&k) {
                b.insert(k, v);
            } else {
                let all: Vec<String> = a_names
                    .iter()
                    .chain(&b_names)
                    .map(|n| format!("`{n}`"))
                    .collect();
                return Err(D::Error::custom(format!(
                    "unknown field `{k}`, expected one of {}",
                    all.join(", ")
                )));
            }
        }
        Ok(Flat(part::<A, D::Error>(a)?, part::<B, D::Error>(b)?))
    }
}

/// Separates a field path from the message in the errors of [`Flat`] (a path is lost when a
/// deserialiser is given a `serde_json::Value`, so it travels in the message).
const PATH_MARK: &str = " \u{1f} ";

/// One part of a [`Flat`], its error prefixed with the path of the field it is about.
fn part<T: DeserializeOwned, E: serde::de::Error>(
    map: Map<String, Value>,
) -> std::result::Result<T, E> {
    let mut track = serde_path_to_error::Track::new();
    let de = serde_path_to_error::Deserializer::new(Value::Object(map), &mut track);
    T::deserialize(de).map_err(|e| {
        let path = track.path().to_string();
        if path.is_empty() || path == "." {
            E::custom(e)
        } else {
            E::custom(format!("{path}{PATH_MARK}{e}"))
        }
    })
}

/// Refuses a non-finite number anywhere in `table` (JSON, through which tables are read, has
/// none: NaN would arrive as `null`), naming its path.
fn check_finite(name: &str, prefix: &str, v: &toml::Value) -> Result<()> {
    match v {
        toml::Value::Float(x) if !x.is_finite() => Err(SimError::Inconsistent {
            field: format!("controller.{name}.{prefix}"),
            reason: format!("must be a finite number, got {x}"),
        }),
        toml::Value::Array(items) => items
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| check_finite(name, &format!("{prefix}[{i}]"), x)),
        toml::Value::Table(t) => t
            .iter()
            .try_for_each(|(k, x)| check_finite(name, &format!("{prefix}.{k}"), x)),
        _ => Ok(()),
    }
}

/// Reads `T` from `table` (missing fields from `defaults`, unknown ones refused); the error
/// names `controller.<name>.<field>`.
pub fn from_table<T: DeserializeOwned + Serialize>(
    name: &str,
    table: &toml::Table,
    defaults: &T,
) -> Result<T> {
    for (k, v) in table {
        check_finite(name, k, v)?;
    }
    let mut merged = match serde_json::to_value(defaults) {
        Ok(Value::Object(m)) => m,
        _ => Map::new(),
    };
    let given = serde_json::to_value(table).map_err(|e| SimError::Inconsistent {
        field: format!("controller.{name}"),
        reason: e.to_string(),
    })?;
    if let Value::Object(g) = given {
        merged.extend(g);
    }
    let mut track = serde_path_to_error::Track::new();
    let de = serde_path_to_error::Deserializer::new(Value::Object(merged), &mut track);
    T::deserialize(de).map_err(|e| {
        let mut path = track.path().to_string();
        let mut reason = e.to_string().trim().to_string();
        if let Some((inner, msg)) = reason.split_once(PATH_MARK) {
            path = if path.is_empty() || path == "." {
                inner.to_string()
            } else {
                format!("{path}.{inner}")
            };
            reason = msg.to_string();
        }
        let field = if path.is_empty() || path == "." {
            format!("controller.{name}")
        } else {
            format!("controller.{name}.{path}")
        };
        SimError::Inconsistent { field, reason }
    })
}

/// `value` as JSON (the parameters recorded in a log's metadata, and Python's `defaults()`).
pub fn to_json<T: Serialize>(name: &str, value: &T) -> Result<Value> {
    serde_json::to_value(value).map_err(|e| SimError::Inconsistent {
        field: format!("controller.{name}"),
        reason: e.to_string(),
    })
}

/// A core parameter error as a simulator error naming `controller.<name>.<parameter>`, with
/// the value given when the table has it.
///
/// A bounds error also quotes the bounds the table gives (`FirstOrderARRC(phi_max=-1)`: the
/// default `phi_hat0 = 0` lies outside, and the message shows `phi_max = -1`).
pub fn param_error(name: &str, table: &toml::Table, e: arrc_core::ParamError) -> SimError {
    use arrc_core::ParamError as P;
    let param = param_name(&e);
    let base = param.split('[').next().unwrap_or(param);
    let mut got = table
        .get(base)
        .map(|v| format!(", got {v}"))
        .unwrap_or_default();
    let bounds: &[&str] = match &e {
        P::InitialOutsideBounds { lower, upper, .. } => &[lower, upper],
        P::BoundsInverted { upper, .. } => &[upper],
        _ => &[],
    };
    for b in bounds {
        if let Some(v) = table.get(*b) {
            got.push_str(&format!(", {b} = {v}"));
        }
    }
    SimError::Inconsistent {
        field: format!("controller.{name}.{param}"),
        reason: format!("{e}{got}"),
    }
}

/// The parameter a core error names.
fn param_name(e: &arrc_core::ParamError) -> &'static str {
    use arrc_core::ParamError as P;
    match *e {
        P::NotFinite { name }
        | P::NotPositive { name }
        | P::Negative { name }
        | P::BoundsInverted { name, .. }
        | P::InitialOutsideBounds { name, .. }
        | P::TooSmall { name, .. }
        | P::Invalid { name, .. } => name,
        #[allow(unreachable_patterns)]
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::{ArcSettings, DtrcSettings, Settings};

    fn err<T: DeserializeOwned + Serialize>(text: &str, defaults: &T) -> String {
        let table: toml::Table = text.parse().unwrap();
        match from_table("arc", &table, defaults) {
            Ok(_) => panic!("accepted {text}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn errors_name_the_field_inside_a_flat_pair() {
        let d = ArcSettings::defaults();
        let e = err("theta_min = [1.0, 2.0]", &d);
        assert!(e.contains("controller.arc.theta_min"), "{e}");
        let e = err("sign = \"round\"", &d);
        assert!(
            e.contains("controller.arc.sign") && e.contains("smooth"),
            "{e}"
        );
        let e = err("kk = 1.0", &d);
        assert!(e.contains("kk") && e.contains("`k`"), "{e}");
        let e = err("kp = \"x\"", &DtrcSettings::defaults());
        assert!(e.contains("controller.arc.kp"), "{e}");
    }

    #[test]
    fn non_finite_values_are_refused_by_path() {
        let d = ArcSettings::defaults();
        let e = err("k = nan", &d);
        assert!(
            e.contains("controller.arc.k") && e.contains("finite"),
            "{e}"
        );
        let e = err("gamma = [1.0, inf, 1.0, 0.0]", &d);
        assert!(e.contains("controller.arc.gamma[1]"), "{e}");
    }
}
