//! A validated sweep: the base scenario, the grid and the seeds, every value checked before any
//! run, and the order of the runs.

use std::path::{Path, PathBuf};

use std::collections::HashMap;

use crate::error::{one_line, Result, SimError};
use crate::scenario::overrides::key_levels;
use crate::scenario::profile::Profile;

use super::point::Point;
use super::row::RowScalars;
use super::spec::{ScenarioSource, SweepSpec};
use super::subject::{SweepController, SweepScenario};

/// Most runs one sweep may have (grid points × seeds). Every point is checked before the
/// first run and every run keeps a row until the table is written, so the count is refused
/// (naming it and the memory its rows would take, [`row_bytes`]) before anything is built.
pub const MAX_RUNS: usize = 100_000;

/// Bytes one run's row takes while a sweep with `keys` grid keys runs (its result slot, its
/// row and its grid values): a lower bound of the memory a sweep's plan needs per run.
pub fn row_bytes(keys: usize) -> usize {
    use super::driver::SweepRow;
    std::mem::size_of::<Option<Result<(SweepRow, Option<SimError>)>>>()
        + std::mem::size_of::<SweepRow>()
        + keys * std::mem::size_of::<toml::Value>()
}

/// `bytes` in the largest binary unit below it (`4.2 GiB`).
fn human_bytes(bytes: u128) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut unit = 0;
    while v >= 1024.0 && unit + 1 < UNITS.len() {
        v /= 1024.0;
        unit += 1;
    }
    format!("{v:.1} {}", UNITS[unit])
}

/// A sweep whose every field has been checked: the runs are the grid's Cartesian product times
/// the seeds, numbered `0..len()` in **grid order**: the first grid key varies slowest, the last
/// fastest, and the seeds fastest of all (run `r` has seed `seeds[r % seeds.len()]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Profile, duration and `[set]` applied; shared by the [`Point`]s of [`Sweep::task`].
    base: SweepScenario,
    controller: SweepController,
    duration_s: Option<f64>,
    keys: Vec<String>,
    values: Vec<Vec<toml::Value>>,
    seeds: Vec<u64>,
    protect: Vec<PathBuf>,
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

/// The field a key edits, whichever separator it is written with (`plant__mass`, `plant.mass`).
fn canonical(key: &str) -> String {
    key_levels(key).join(".")
}

impl Sweep {
    /// Checks a spec as a whole before any run (see the [module docs](super)); relative
    /// scenario paths are taken from `path`'s folder, and errors name `path` and the field
    /// (`grid.k[2]`, `set.plant.mass`, `seeds[1]`, `grid` for a point whose values clash).
    pub fn from_spec(spec: &SweepSpec, path: Option<&Path>) -> Result<Sweep> {
        let err = |field: &str, reason: String| SimError::sweep_spec(path, field, reason);
        let dir = path.and_then(Path::parent);
        let source = ScenarioSource::from_name(&spec.scenario, dir);
        let scenario = |e: SimError| err("scenario", one_line(&e.to_string()));
        let mut base = source.load().map_err(scenario)?;
        base = base
            .with_profile(spec.profile)
            .map_err(|e| err("profile", reason_of(&e, "profile")))?;
        base.validate().map_err(scenario)?;
        let controller = spec.controller;
        base.check_controller(controller)
            .map_err(|e| err("controller", reason_of(&e, "controller")))?;
        if let Some(d) = spec.duration_s {
            base.set_duration(d)
                .map_err(|e| err("duration_s", one_line(&e.to_string())))?;
        }
        // Each field edited once: by `[set]` or by the grid, under one spelling.
        let mut edited: HashMap<String, String> = HashMap::new();
        let mut claim = |key: &str, field: &str| -> Result<()> {
            let c = canonical(key);
            if c == "seed" && field.starts_with("grid.") {
                return Err(err(field, "the seed is swept by `seeds`".into()));
            }
            if c == "duration_s" && spec.duration_s.is_some() {
                return Err(err(
                    field,
                    "the spec's `duration_s` replaces it in every run; drop one of them".into(),
                ));
            }
            match edited.insert(c, field.to_string()) {
                Some(other) => Err(err(
                    field,
                    format!("`{other}` edits the same field; drop one of them"),
                )),
                None => Ok(()),
            }
        };
        for (key, value) in &spec.set {
            let field = format!("set.{key}");
            claim(key, &field)?;
            base.apply(controller, key, value.clone())
                .map_err(|e| err(&field, reason_of(&e, key)))?;
        }
        let seeds = match &spec.seeds {
            None => vec![base.seed()],
            Some(v) => parse_seeds(v)
                .and_then(|s| check_distinct(&s).map(|()| s))
                .map_err(|(field, reason)| err(&field, reason))?,
        };
        let mut keys = Vec::with_capacity(spec.grid.len());
        let mut values = Vec::with_capacity(spec.grid.len());
        for (key, value) in &spec.grid {
            let field = format!("grid.{key}");
            claim(key, &field)?;
            let list = match value {
                toml::Value::Array(list) if list.is_empty() => {
                    return Err(err(&field, "an empty list gives no runs".into()))
                }
                toml::Value::Array(list) => list,
                other => {
                    return Err(err(
                        &field,
                        format!(
                            "a list of values is needed, got the {} `{}`",
                            other.type_str(),
                            one_line(&other.to_string())
                        ),
                    ))
                }
            };
            check_distinct_values(&field, list).map_err(|(f, reason)| err(&f, reason))?;
            keys.push(key.clone());
            values.push(list.clone());
        }
        // Counted exactly (u128: at most 2^64 values per key in memory, few keys) before any
        // point is checked or any row allocated.
        let runs = values
            .iter()
            .map(|v| v.len() as u128)
            .chain([seeds.len() as u128])
            .try_fold(1_u128, |n, len| n.checked_mul(len));
        if runs.is_none_or(|n| n > MAX_RUNS as u128) {
            let count = runs.map_or_else(|| "more than 2^128".to_string(), |n| n.to_string());
            let memory = runs
                .and_then(|n| n.checked_mul(row_bytes(values.len()) as u128))
                .map_or_else(|| "more than 2^128 B".to_string(), human_bytes);
            return Err(err(
                "grid",
                format!(
                    "{count} runs (grid points × seeds) would need at least {memory} for \
                     their rows and a check of every point; at most {MAX_RUNS} runs"
                ),
            ));
        }
        // At most MAX_RUNS: no overflow.
        let points = values.iter().map(Vec::len).product::<usize>();
        let sweep = Sweep {
            base,
            controller,
            duration_s: spec.duration_s,
            keys,
            values,
            seeds,
            protect: source
                .file()
                .into_iter()
                .chain(path)
                .map(Path::to_path_buf)
                .collect(),
        };
        if !sweep.keys.is_empty() {
            sweep.check_points(points).map_err(|(f, r)| err(&f, r))?;
        }
        Ok(sweep)
    }

    /// Reads, parses and checks a spec file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Sweep> {
        let path = path.as_ref();
        Self::from_spec(&SweepSpec::from_file(path)?, Some(path))
    }

    /// Applies every grid point as a whole to the base (values fine one by one can clash:
    /// θ̂(0) above θmax). The first point refused is then tried value by value, so that the
    /// error names the value (`grid.k[2]`) or key (`grid.kk`) that is wrong alone, and else
    /// the point (`grid`). One pass over the points: linear in their number.
    fn check_points(&self, points: usize) -> std::result::Result<(), (String, String)> {
        for g in 0..points {
            let overrides = self.overrides_of_point(g);
            let mut s = self.base.clone();
            let Err(e) = overrides
                .iter()
                .try_for_each(|(k, v)| s.apply(self.controller, k, v.clone()))
            else {
                continue;
            };
            for ((key, v), i) in overrides.iter().zip(self.digits(g)) {
                let mut alone = self.base.clone();
                if let Err(e) = alone.apply(self.controller, key, v.clone()) {
                    let reason = reason_of(&e, key);
                    let field = if is_bad_key(&reason) {
                        format!("grid.{key}")
                    } else {
                        format!("grid.{key}[{i}]")
                    };
                    return Err((field, reason));
                }
            }
            return Err((
                "grid".into(),
                format!(
                    "the point {} is refused: {}",
                    label(&overrides),
                    one_line(&e.to_string())
                ),
            ));
        }
        Ok(())
    }

    /// Run `run` as a self-contained [`Point`] (the base scenario shared, not copied): what a
    /// Python worker runs, giving the row [`Sweep::run`] gives; `None` past the end.
    pub fn task(&self, run: usize) -> Option<Point> {
        let (overrides, seed) = self.point(run)?;
        Some(Point {
            scenario: ScenarioSource::shared(&self.base),
            controller: self.controller,
            profile: Profile::Ideal,
            overrides,
            seed: Some(seed),
            duration_s: self.duration_s,
        })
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
    pub fn controller(&self) -> SweepController {
        self.controller
    }

    /// The base scenario: profile, `duration_s` and fixed overrides applied, no grid value.
    pub fn base(&self) -> &SweepScenario {
        &self.base
    }

    /// Whether the runs are X-Y runs (their rows have the X-Y columns).
    pub fn is_xy(&self) -> bool {
        self.base.is_xy()
    }

    /// The table's column names (the CSV's header, Python's `SweepResult.columns`): `run`, the
    /// grid keys, `seed`, then [`RowScalars::column_names`] (single-axis: the columns of
    /// [`RunScalars::COLUMNS`](crate::RunScalars::COLUMNS); X-Y: the contour's, then each
    /// axis's under `x.` and `y.`).
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["run".to_string()];
        h.extend(self.keys.iter().cloned());
        h.push("seed".into());
        h.extend(RowScalars::column_names(self.is_xy()));
        h
    }

    /// Each grid key's values, in the order of [`Sweep::keys`].
    pub fn values(&self) -> &[Vec<toml::Value>] {
        &self.values
    }

    /// The duration replacing the scenario's, if any.
    pub fn duration_s(&self) -> Option<f64> {
        self.duration_s
    }

    /// Files a per-run log must never replace (the spec and scenario files).
    pub fn protected(&self) -> &[PathBuf] {
        &self.protect
    }

    /// The value index of each grid key at point `g` (mixed radix, the last key's digit the
    /// fastest).
    fn digits(&self, mut g: usize) -> Vec<usize> {
        let mut d: Vec<usize> = self
            .values
            .iter()
            .rev()
            .map(|list| {
                let n = list.len().max(1);
                let i = g % n;
                g /= n;
                i
            })
            .collect();
        d.reverse();
        d
    }

    /// The grid values of point `g`, `(key, value)` in grid order.
    fn overrides_of_point(&self, g: usize) -> Vec<(String, toml::Value)> {
        self.keys
            .iter()
            .zip(&self.values)
            .zip(self.digits(g))
            .filter_map(|((key, list), i)| Some((key.clone(), list.get(i)?.clone())))
            .collect()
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

/// A grid key's values are distinct (a repeated value repeats its runs): one hash of each
/// value's TOML text, linear in their number.
fn check_distinct_values(
    field: &str,
    values: &[toml::Value],
) -> std::result::Result<(), (String, String)> {
    let mut seen = HashMap::with_capacity(values.len());
    for (i, v) in values.iter().enumerate() {
        if let Some(j) = seen.insert(v.to_string(), i) {
            return Err((
                format!("{field}[{i}]"),
                format!(
                    "`{}` is already {field}[{j}]: a repeated value repeats its runs",
                    crate::error::elide(&one_line(&v.to_string()), 100)
                ),
            ));
        }
    }
    Ok(())
}
