//! A validated sweep: the base scenario, the grid and the seeds, every value checked before any
//! run, and the order of the runs.

use std::path::{Path, PathBuf};

use crate::controllers::ControllerKind;
use crate::error::{one_line, Result, SimError};
use crate::run::closed_loop::{prepare, RunOptions};
use crate::scenario::overrides::apply_override;
use crate::scenario::Scenario;

use super::spec::{ScenarioSource, SweepSpec};

/// Most runs one sweep may have (grid points × seeds).
pub const MAX_RUNS: usize = 10_000_000;

/// A sweep whose every field has been checked: the runs are the grid's Cartesian product times
/// the seeds, numbered `0..len()` in **grid order**: the first grid key varies slowest, the last
/// fastest, and the seeds fastest of all (run `r` has seed `seeds[r % seeds.len()]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    base: Scenario,
    controller: ControllerKind,
    duration_s: Option<f64>,
    keys: Vec<String>,
    values: Vec<Vec<toml::Value>>,
    seeds: Vec<u64>,
    protect: Vec<PathBuf>,
}

fn spec_err(path: Option<&Path>, field: impl Into<String>, reason: impl Into<String>) -> SimError {
    SimError::SweepSpec {
        path: path.map(Path::to_path_buf),
        field: field.into(),
        reason: reason.into(),
    }
}

/// The message of an override's error, without the `invalid `key`: ` that repeats its key.
fn reason_of(e: &SimError, key: &str) -> String {
    match e {
        SimError::Inconsistent { field, reason } if field == key => one_line(reason),
        other => one_line(&other.to_string()),
    }
}

/// Whether an override's error is about the key itself rather than its value.
fn is_bad_key(reason: &str) -> bool {
    reason.starts_with("not a scenario field") || reason.starts_with("unknown field")
}

impl Sweep {
    /// Checks a sweep given piece by piece (the Python API's path): `base` is the scenario with
    /// its profile already applied; `fixed` overrides go on every run; `grid` is
    /// `(key, values)` in the order the runs vary (first slowest); `seeds` are distinct (empty:
    /// the base scenario's seed alone). Every key and every value is applied to the base
    /// scenario ([`apply_override`]), and every grid point as a whole, before this returns; an
    /// error names the field (`grid.k[2]`, `set.plant.mass`, `seeds`).
    pub fn new(
        base: Scenario,
        controller: ControllerKind,
        fixed: &[(String, toml::Value)],
        grid: Vec<(String, Vec<toml::Value>)>,
        seeds: Vec<u64>,
        duration_s: Option<f64>,
    ) -> Result<Sweep> {
        Self::checked(base, controller, fixed, grid, seeds, duration_s, None)
    }

    /// Checks a parsed spec; relative scenario paths are taken from `path`'s folder, and
    /// errors name `path`.
    pub fn from_spec(spec: &SweepSpec, path: Option<&Path>) -> Result<Sweep> {
        let dir = path.and_then(Path::parent);
        let source = ScenarioSource::from_name(&spec.scenario, dir);
        let base = source
            .load()
            .map_err(|e| spec_err(path, "scenario", one_line(&e.to_string())))?;
        let base = spec.profile.apply(base);
        let mut grid = Vec::new();
        for (key, value) in spec.grid_in_order() {
            match value {
                toml::Value::Array(values) => grid.push((key, values)),
                other => {
                    return Err(spec_err(
                        path,
                        format!("grid.{key}"),
                        format!(
                            "a list of values is needed, got the {} `{}`",
                            other.type_str(),
                            one_line(&other.to_string())
                        ),
                    ))
                }
            }
        }
        let seeds = match &spec.seeds {
            None => Vec::new(),
            Some(v) => parse_seeds(v).map_err(|(field, reason)| spec_err(path, field, reason))?,
        };
        let mut sweep = Self::checked(
            base,
            spec.controller,
            &spec.set_in_order(),
            grid,
            seeds,
            spec.duration_s,
            path,
        )?;
        sweep.protect = source.file().into_iter().map(Path::to_path_buf).collect();
        sweep.protect.extend(path.map(Path::to_path_buf));
        Ok(sweep)
    }

    /// Reads, parses and checks a spec file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Sweep> {
        let path = path.as_ref();
        Self::from_spec(&SweepSpec::from_file(path)?, Some(path))
    }

    fn checked(
        mut base: Scenario,
        controller: ControllerKind,
        fixed: &[(String, toml::Value)],
        grid: Vec<(String, Vec<toml::Value>)>,
        seeds: Vec<u64>,
        duration_s: Option<f64>,
        path: Option<&Path>,
    ) -> Result<Sweep> {
        base.validate()
            .map_err(|e| spec_err(path, "scenario", one_line(&e.to_string())))?;
        if let Some(d) = duration_s {
            let options = RunOptions {
                seed: None,
                duration_s: Some(d),
            };
            prepare(&base, &options)
                .map_err(|e| spec_err(path, "duration_s", one_line(&e.to_string())))?;
        }
        for (key, value) in fixed {
            apply_override(&mut base, controller, key, value.clone())
                .map_err(|e| spec_err(path, format!("set.{key}"), reason_of(&e, key)))?;
        }
        let seeds = if seeds.is_empty() {
            vec![base.seed]
        } else {
            check_distinct(&seeds).map_err(|(field, reason)| spec_err(path, field, reason))?;
            seeds
        };
        let mut keys = Vec::with_capacity(grid.len());
        let mut values = Vec::with_capacity(grid.len());
        for (key, list) in grid {
            let field = format!("grid.{key}");
            if key == "seed" {
                return Err(spec_err(path, field, "the seed is swept by `seeds`"));
            }
            if key == "duration_s" && duration_s.is_some() {
                return Err(spec_err(
                    path,
                    field,
                    "the spec's `duration_s` replaces it in every run; drop one of them",
                ));
            }
            if list.is_empty() {
                return Err(spec_err(path, field, "an empty list gives no runs"));
            }
            for (i, v) in list.iter().enumerate() {
                let mut s = base.clone();
                if let Err(e) = apply_override(&mut s, controller, &key, v.clone()) {
                    let reason = reason_of(&e, &key);
                    let f = if is_bad_key(&reason) {
                        field
                    } else {
                        format!("{field}[{i}]")
                    };
                    return Err(spec_err(path, f, reason));
                }
            }
            keys.push(key);
            values.push(list);
        }
        let points = values
            .iter()
            .try_fold(1_usize, |n, v| n.checked_mul(v.len()))
            .unwrap_or(usize::MAX);
        let runs = points.saturating_mul(seeds.len());
        if runs > MAX_RUNS {
            return Err(spec_err(
                path,
                "grid",
                format!("{runs} runs (grid points × seeds); at most {MAX_RUNS}"),
            ));
        }
        let sweep = Sweep {
            base,
            controller,
            duration_s,
            keys,
            values,
            seeds,
            protect: Vec::new(),
        };
        // Values fine one by one can still clash (θmin above θ̂(0)...): try every grid point.
        if !sweep.keys.is_empty() {
            for g in 0..points {
                let overrides = sweep.overrides_of_point(g);
                let mut s = sweep.base.clone();
                let r = overrides
                    .iter()
                    .try_for_each(|(k, v)| apply_override(&mut s, controller, k, v.clone()))
                    .and_then(|()| {
                        let options = RunOptions {
                            seed: None,
                            duration_s,
                        };
                        prepare(&s, &options).map(|_| ())
                    });
                if let Err(e) = r {
                    return Err(spec_err(
                        path,
                        "grid",
                        format!(
                            "the point {} is refused: {}",
                            label(&overrides),
                            one_line(&e.to_string())
                        ),
                    ));
                }
            }
        }
        Ok(sweep)
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.points() * self.seeds.len()
    }

    /// Whether the sweep has no run (never, once checked).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of grid points (1 without a grid).
    pub fn points(&self) -> usize {
        self.values.iter().map(Vec::len).product()
    }

    /// The grid's keys, in grid order.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// The seeds, in order.
    pub fn seeds(&self) -> &[u64] {
        &self.seeds
    }

    /// The controller.
    pub fn controller(&self) -> ControllerKind {
        self.controller
    }

    /// The base scenario: profile and fixed overrides applied, no grid value.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// The duration replacing the scenario's, if any.
    pub fn duration_s(&self) -> Option<f64> {
        self.duration_s
    }

    /// Files a per-run log must never replace (the spec and scenario files).
    pub fn protected(&self) -> &[PathBuf] {
        &self.protect
    }

    /// The grid values of point `g` (mixed radix, the last key's digit the fastest).
    fn overrides_of_point(&self, mut g: usize) -> Vec<(String, toml::Value)> {
        let mut picked: Vec<(String, toml::Value)> = self
            .keys
            .iter()
            .zip(&self.values)
            .rev()
            .filter_map(|(key, list)| {
                let n = list.len().max(1);
                let v = list.get(g % n)?.clone();
                g /= n;
                Some((key.clone(), v))
            })
            .collect();
        picked.reverse();
        picked
    }

    /// Run `run`'s grid overrides (`(key, value)` in grid order) and seed; `None` past the end.
    pub fn point(&self, run: usize) -> Option<(Vec<(String, toml::Value)>, u64)> {
        if run >= self.len() {
            return None;
        }
        let n = self.seeds.len();
        let seed = *self.seeds.get(run % n)?;
        Some((self.overrides_of_point(run / n), seed))
    }

    /// `k = 10.0, gamma = [...], seed = 3`: run `run` in words (errors, progress).
    pub fn label(&self, run: usize) -> String {
        match self.point(run) {
            Some((o, seed)) if o.is_empty() => format!("seed = {seed}"),
            Some((o, seed)) => format!("{}, seed = {seed}", label(&o)),
            None => format!("run {run}"),
        }
    }
}

fn label(overrides: &[(String, toml::Value)]) -> String {
    overrides
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `seeds = n` (0 … n−1) or `seeds = [a, b, ...]`; the error's field and reason.
fn parse_seeds(v: &toml::Value) -> std::result::Result<Vec<u64>, (String, String)> {
    let seed = |field: String, v: &toml::Value| match v {
        toml::Value::Integer(i) if *i >= 0 => Ok(*i as u64),
        other => Err((
            field,
            format!(
                "a seed is an integer in [0, 2^63 - 1], got `{}`",
                one_line(&other.to_string())
            ),
        )),
    };
    match v {
        toml::Value::Integer(n) if *n >= 1 && *n as u64 <= MAX_RUNS as u64 => {
            Ok((0..*n as u64).collect())
        }
        toml::Value::Integer(n) => Err((
            "seeds".into(),
            format!("a count of seeds is in [1, {MAX_RUNS}], got {n}"),
        )),
        toml::Value::Array(list) => {
            let seeds = list
                .iter()
                .enumerate()
                .map(|(i, x)| seed(format!("seeds[{i}]"), x))
                .collect::<std::result::Result<Vec<_>, _>>()?;
            if seeds.is_empty() {
                return Err(("seeds".into(), "an empty list gives no runs".into()));
            }
            Ok(seeds)
        }
        other => Err((
            "seeds".into(),
            format!(
                "a count (seeds = 100) or a list (seeds = [0, 7]) is needed, got the {} `{}`",
                other.type_str(),
                one_line(&other.to_string())
            ),
        )),
    }
}

fn check_distinct(seeds: &[u64]) -> std::result::Result<(), (String, String)> {
    let mut seen = std::collections::BTreeMap::new();
    for (i, s) in seeds.iter().enumerate() {
        if let Some(j) = seen.insert(*s, i) {
            return Err((
                format!("seeds[{i}]"),
                format!("seed {s} is already seeds[{j}]: a repeated seed repeats its run"),
            ));
        }
    }
    Ok(())
}
