//! The parallel driver: every run of a [`Sweep`] on a rayon pool, rows back in grid order.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{one_line, Result, SimError};
use crate::run::log_sink::{LogOptions, LogSink};

use super::plan::Sweep;
use super::point::{run_point_logged, PointRow};
use super::subject::SweepScenario;

/// Most worker threads a sweep may ask for (`--jobs`); a sweep never starts more threads than
/// it has runs.
pub const MAX_JOBS: usize = 1024;

/// One row of a sweep's table: the run's index, its grid values and its [`PointRow`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Index of the run in grid order.
    pub run: usize,
    /// The grid values of the run, in the order of [`Sweep::keys`].
    pub values: Vec<toml::Value>,
    /// Seed, metrics and counts.
    pub row: PointRow,
}

/// How a sweep runs.
#[derive(Default)]
pub struct SweepOptions<'a> {
    /// Worker threads (`None`: one per core), at most [`MAX_JOBS`]; no more than the sweep
    /// has runs are started. The rows do not depend on it.
    pub jobs: Option<usize>,
    /// Folder for one MCAP log per run, `run-<index>.mcap` (created if missing).
    pub logs: Option<PathBuf>,
    /// How those logs are written (their `protect` list gets the sweep's spec and scenario
    /// files).
    pub log_options: LogOptions,
    /// Called after every run with `(runs done, total)`, from any worker thread; returning
    /// `false` cancels the runs not yet started ([`SimError::SweepCancelled`]).
    pub progress: Option<&'a (dyn Fn(usize, usize) -> bool + Sync)>,
}

/// The log file of run `run` of a sweep of `total` runs: `run-0007.mcap`, the index padded to
/// the width of the largest (at least 4 digits), so that names sort in grid order.
pub fn log_file_name(run: usize, total: usize) -> String {
    let width = total.saturating_sub(1).to_string().len().max(4);
    format!("run-{run:0width$}.mcap")
}

impl Sweep {
    /// Runs every point, `options.jobs` at a time, and returns the rows in grid order. No run
    /// keeps a trace: memory is one run's state per job plus one row per run. The rows are
    /// bit-identical whatever `jobs` is, and equal to [`run_point`](super::run_point) of each
    /// point alone. The first failing run (in grid order) stops the sweep with
    /// [`SimError::SweepRun`].
    pub fn run(&self, options: &SweepOptions<'_>) -> Result<Vec<SweepRow>> {
        match self.run_partial(options) {
            (rows, None) => Ok(rows),
            (_, Some(e)) => Err(e),
        }
    }

    /// The number of worker threads for `jobs` ([`SweepOptions::jobs`]): refused when 0 or
    /// over [`MAX_JOBS`], and never more than the runs.
    pub fn worker_threads(&self, jobs: Option<usize>) -> Result<usize> {
        let jobs = match jobs {
            Some(n) if n == 0 || n > MAX_JOBS => {
                return Err(SimError::OutOfRange {
                    field: "jobs".into(),
                    value: n as f64,
                    range: format!("an integer in [1, {MAX_JOBS}]"),
                })
            }
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        Ok(jobs.min(self.len()).max(1))
    }

    /// [`Sweep::run`] that keeps what finished: the rows of every run that completed (in grid
    /// order; a run whose log failed keeps its row), and the first error in grid order, if
    /// any (after which no new run starts).
    pub fn run_partial(&self, options: &SweepOptions<'_>) -> (Vec<SweepRow>, Option<SimError>) {
        match self.run_inner(options) {
            Ok(done) => done,
            Err(e) => (Vec::new(), Some(e)),
        }
    }

    fn run_inner(&self, options: &SweepOptions<'_>) -> Result<(Vec<SweepRow>, Option<SimError>)> {
        let jobs = self.worker_threads(options.jobs)?;
        if let Some(dir) = &options.logs {
            std::fs::create_dir_all(dir).map_err(|source| SimError::Io {
                action: "cannot create the log folder",
                path: dir.clone(),
                source,
            })?;
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .thread_name(|i| format!("arrc-sweep-{i}"))
            .build()
            .map_err(|e| SimError::Inconsistent {
                field: "jobs".into(),
                reason: format!("cannot start {jobs} worker threads: {e}"),
            })?;
        let total = self.len();
        let seeds = self.seeds().len();
        let done = &AtomicUsize::new(0);
        let stop = &AtomicBool::new(false);
        let logs = options.logs.as_deref();
        // Each grid point's scenario is built once, shared by its seeds' runs, and dropped
        // when they are done: at most a few per job are alive.
        type Done = Option<Result<(SweepRow, Option<SimError>)>>;
        let results: Vec<Done> = pool.install(|| {
            (0..self.points())
                .into_par_iter()
                .with_max_len(1)
                .flat_map(|g| {
                    let scenario = if stop.load(Ordering::Relaxed) {
                        None
                    } else {
                        Some(Arc::new(self.point_scenario(g)))
                    };
                    (0..seeds).into_par_iter().with_max_len(1).map(move |j| {
                        let run = g * seeds + j;
                        let prepared = scenario.as_deref()?;
                        if stop.load(Ordering::Relaxed) {
                            return None;
                        }
                        let r = match prepared {
                            Ok(sc) => self.run_prepared(run, sc, logs, &options.log_options),
                            // The point's error is reported once, by its first run.
                            Err(e) if j == 0 => Err(SimError::SweepRun {
                                run,
                                point: self.label(run),
                                source: Box::new(SimError::Inconsistent {
                                    field: "grid".into(),
                                    reason: one_line(&e.to_string()),
                                }),
                            }),
                            Err(_) => return None,
                        };
                        if !matches!(r, Ok((_, None))) {
                            stop.store(true, Ordering::Relaxed);
                        }
                        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                        if let Some(p) = options.progress {
                            if !p(n, total) {
                                stop.store(true, Ordering::Relaxed);
                            }
                        }
                        Some(r)
                    })
                })
                .collect()
        });
        let mut rows = Vec::with_capacity(total);
        let mut first = None;
        let mut skipped = false;
        for r in results {
            match r {
                Some(Ok((row, log_error))) => {
                    rows.push(row);
                    if let Some(e) = log_error {
                        first.get_or_insert(e);
                    }
                }
                Some(Err(e)) => {
                    first.get_or_insert(e);
                }
                None => skipped = true,
            }
        }
        if skipped && first.is_none() {
            first = Some(SimError::SweepCancelled {
                done: done.load(Ordering::Relaxed),
                total,
            });
        }
        Ok((rows, first))
    }

    /// The scenario of grid point `g` (`run / seeds().len()`): the base with its grid values.
    fn point_scenario(&self, g: usize) -> Result<SweepScenario> {
        let (overrides, _) =
            self.point(g * self.seeds().len())
                .ok_or_else(|| SimError::Inconsistent {
                    field: "run".into(),
                    reason: format!("the sweep has {} runs", self.len()),
                })?;
        let mut s = self.base().clone();
        for (k, v) in overrides {
            s.apply(self.controller(), &k, v)?;
        }
        Ok(s)
    }

    /// Runs `run` on its point's scenario (grid values applied), with its seed and log: the
    /// row, and the log's error if the run finished but its log did not.
    fn run_prepared(
        &self,
        run: usize,
        scenario: &SweepScenario,
        logs: Option<&Path>,
        log_options: &LogOptions,
    ) -> Result<(SweepRow, Option<SimError>)> {
        let fail = |source: SimError| SimError::SweepRun {
            run,
            point: self.label(run),
            source: Box::new(source),
        };
        let (overrides, seed) = self.point(run).ok_or_else(|| {
            fail(SimError::Inconsistent {
                field: "run".into(),
                reason: format!("the sweep has {} runs", self.len()),
            })
        })?;
        let log = logs.map(|dir| {
            let mut o = log_options.clone();
            o.write.protect.extend(self.protected().iter().cloned());
            LogSink::new(dir.join(log_file_name(run, self.len())), o)
        });
        let (row, logged) = run_point_logged(
            scenario,
            self.controller(),
            &[],
            Some(seed),
            self.duration_s(),
            log,
            None,
        )
        .map_err(fail)?;
        let row = SweepRow {
            run,
            values: overrides.into_iter().map(|(_, v)| v).collect(),
            row,
        };
        Ok((row, logged.and_then(Result::err).map(fail)))
    }

    /// Run `run` alone (with its log in `logs`, if given): the same row as in [`Sweep::run`].
    pub fn run_one(
        &self,
        run: usize,
        logs: Option<&Path>,
        log_options: &LogOptions,
    ) -> Result<SweepRow> {
        let g = run / self.seeds().len().max(1);
        let scenario = self
            .point_scenario(g)
            .map_err(|source| SimError::SweepRun {
                run,
                point: self.label(run),
                source: Box::new(source),
            })?;
        match self.run_prepared(run, &scenario, logs, log_options)? {
            (row, None) => Ok(row),
            (_, Some(e)) => Err(e),
        }
    }
}
