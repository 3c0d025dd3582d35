//! The X-Y loop: the single-axis loop twice ([`Axis`], the per-sample piece both loops run),
//! on the contour of an [`XyScenario`], with the contour error of the tool's true position and
//! the metrics of each axis and of the contour (docs/model.md § X-Y stage).
//!
//! Sample `k`: the contour gives both desired points at `t_k`; both axes measure
//! ([`Axis::measure`]), both controllers step ([`Axis::control`]); with the cross-coupled PD a
//! correction along the path's normal is added to both inputs; both plants move
//! ([`Axis::advance`]). The contour error is taken at `t_k`, before the plants move, on the
//! tool's true position ([`XyGeometry::tool`](crate::XyGeometry::tool) of the axes' true
//! positions). The axes do not interact (the Y axis's reaction force is perpendicular to X),
//! so with the Y axis at rest the X axis is the single-axis run of [`XyScenario::axis`] bit
//! for bit.

use std::fmt;

use crate::controllers::{ControllerKind, ControllerSettings, SimController};
use crate::error::{Result, SimError};
use crate::run::axis::{input, write_loop_values, Axis, PlantSide, StatusCounts};
use crate::run::closed_loop::{loop_info, RunOptions};
use crate::run::contour_metrics::{ContourAccumulator, ContourMetrics};
use crate::run::metrics::{Metrics, MetricsPair};
use crate::run::sink::{AxisSample, Layout, Sink, XyLayout, XySink};
use crate::run::trace::{Trace, TraceSink};
use crate::scenario::{on_axis, AxisName, XyScenario};
use crate::signals::{
    contour_index as ci, loop_index as li, Signal, CONTOUR_SIGNALS, LOOP_SIGNALS,
};
use crate::world::faults::FaultCounts;

/// Name of the cross-coupled PD (Koren) on the command line, in Python and in tables.
pub const CROSS_COUPLED_PD: &str = "pid-cc";

/// What controls the two axes: a controller per axis, and whether the cross-coupled PD's
/// correction is added (docs/model.md § Cross-coupled PD).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct XyControllers {
    /// The X axis's controller.
    pub x: ControllerKind,
    /// The Y axis's controller.
    pub y: ControllerKind,
    /// Add the cross-coupling correction (gains: the scenario's `[cross_coupling]`).
    pub cross_coupled: bool,
}

impl XyControllers {
    /// `kind` on both axes, uncoupled.
    pub fn both(kind: ControllerKind) -> Self {
        Self {
            x: kind,
            y: kind,
            cross_coupled: false,
        }
    }

    /// The cross-coupled PD: `pid` on both axes plus the coupling.
    pub fn cross_coupled_pd() -> Self {
        Self {
            cross_coupled: true,
            ..Self::both(ControllerKind::Pid)
        }
    }

    /// Every name [`XyControllers::parse`] takes: the controllers, then `pid-cc`.
    pub fn names() -> Vec<&'static str> {
        ControllerKind::ALL
            .iter()
            .map(|k| k.name())
            .chain([CROSS_COUPLED_PD])
            .collect()
    }

    /// A controller name on both axes, `pid-cc` (the cross-coupled PD), or `X/Y` with a name
    /// for each axis (`arc/pid`).
    pub fn parse(name: &str) -> Result<Self> {
        if name == CROSS_COUPLED_PD {
            return Ok(Self::cross_coupled_pd());
        }
        let kind = |n: &str| -> Result<ControllerKind> {
            n.parse::<ControllerKind>()
                .map_err(|_| SimError::Inconsistent {
                    field: "controller".into(),
                    reason: format!(
                    "unknown controller `{}` for an X-Y scenario; allowed: {}, or X/Y with one \
                     for each axis (arc/pid)",
                    crate::error::one_line(n),
                    Self::names().join(", ")
                ),
                })
        };
        match name.split_once('/') {
            Some((x, y)) => Ok(Self {
                x: kind(x)?,
                y: kind(y)?,
                cross_coupled: false,
            }),
            None => Ok(Self::both(kind(name)?)),
        }
    }
}

impl fmt::Display for XyControllers {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if *self == Self::cross_coupled_pd() {
            f.write_str(CROSS_COUPLED_PD)
        } else if self.x == self.y && !self.cross_coupled {
            f.write_str(self.x.name())
        } else {
            write!(
                f,
                "{}/{}{}",
                self.x,
                self.y,
                if self.cross_coupled { "+cc" } else { "" }
            )
        }
    }
}

/// What an X-Y run keeps besides its metrics.
#[derive(Default)]
pub struct XyRecording<'a> {
    /// Keep every n-th sample in the result's traces (`None`: no trace).
    pub trace_every: Option<u64>,
    /// More consumers of every sample (an [`XyLogSink`](crate::XyLogSink)).
    pub sinks: Vec<&'a mut dyn XySink>,
    /// Progress callback every 1 000 samples with `(done, total)`; `false` stops the run.
    pub progress: Option<&'a mut dyn FnMut(u64, u64) -> bool>,
}

/// One axis of an X-Y run's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct XyAxisResult {
    /// The controller's settings as run.
    pub settings: ControllerSettings,
    /// The axis's metrics (docs/model.md § Metrics) over the contour's period.
    pub metrics: Metrics,
    /// The controller's status counts.
    pub counts: StatusCounts,
    /// Samples affected by each kind of the axis's faults.
    pub faults: FaultCounts,
    /// The axis's recorded signals ([`LOOP_SIGNALS`] and its controller's), empty without a
    /// trace.
    pub trace: Trace,
    /// The controller's signals (`u` first).
    pub signals: &'static [Signal],
    /// The controller's estimate.
    pub estimate: Option<crate::signals::Estimate>,
}

/// The outcome of one X-Y run.
#[derive(Debug, Clone, PartialEq)]
pub struct XyRunResult {
    /// The scenario as run.
    pub scenario: XyScenario,
    /// The controllers.
    pub controllers: XyControllers,
    /// The X axis.
    pub x: XyAxisResult,
    /// The Y axis.
    pub y: XyAxisResult,
    /// The contour metrics.
    pub contour: ContourMetrics,
    /// The [`CONTOUR_SIGNALS`] columns (empty without a trace), each every `trace_every`-th
    /// sample.
    pub contour_trace: Vec<Vec<f64>>,
    /// Number of samples run.
    pub samples: u64,
}

impl XyRunResult {
    /// The column of [`CONTOUR_SIGNALS`] called `name`.
    pub fn contour_column(&self, name: &str) -> Option<&[f64]> {
        let i = crate::signals::position(&CONTOUR_SIGNALS, name)?;
        self.contour_trace.get(i).map(Vec::as_slice)
    }

    /// The signals of the contour trace.
    pub fn contour_signals(&self) -> &'static [Signal] {
        &CONTOUR_SIGNALS
    }
}

/// Runs `scenario` with `controllers` (`options` as for a single axis), keeping what
/// `recording` asks for.
pub fn run_xy(
    scenario: &XyScenario,
    controllers: XyControllers,
    options: &RunOptions,
    recording: XyRecording<'_>,
) -> Result<XyRunResult> {
    let mut scenario = scenario.clone();
    if let Some(seed) = options.seed {
        scenario.seed = seed;
    }
    if let Some(d) = options.duration_s {
        scenario.duration_s = d;
    }
    scenario.validate()?;
    let n = scenario.samples();
    if n == 0 {
        return Err(SimError::EmptyInput);
    }
    let axes = [scenario.axis(AxisName::X), scenario.axis(AxisName::Y)];
    let kinds = [controllers.x, controllers.y];
    let mut settings = Vec::with_capacity(2);
    let mut ctrls: Vec<Box<dyn SimController>> = Vec::with_capacity(2);
    let mut plants = Vec::with_capacity(2);
    let mut dists = Vec::with_capacity(2);
    let mut traces = Vec::with_capacity(2);
    let mut params = Vec::with_capacity(2);
    for ((s, &kind), axis) in axes.iter().zip(&kinds).zip(AxisName::BOTH) {
        let st = s.controller.settings(kind, s.system)?;
        ctrls.push(st.build(&loop_info(s)).map_err(|e| on_axis(e, axis))?);
        params.push(st.to_json()?.to_string());
        settings.push(st);
        plants.push(PlantSide::new(s)?);
        dists.push(s.build_disturbances()?);
    }
    let layouts: Vec<Layout<'_>> = axes
        .iter()
        .zip(&ctrls)
        .zip(&params)
        .zip(kinds)
        .map(|(((s, ctrl), p), kind)| Layout {
            scenario: s,
            controller: kind.into(),
            controller_params: p,
            signals: ctrl.signals(),
            estimate: ctrl.estimate(),
            samples: n,
        })
        .collect();
    for l in &layouts {
        let mut trace = match recording.trace_every {
            Some(every) => Some(TraceSink::new(every)?),
            None => None,
        };
        if let Some(t) = trace.as_mut() {
            t.begin(l)?;
        }
        traces.push(trace);
    }
    let mut sinks = recording.sinks;
    if let [lx, ly] = layouts.as_slice() {
        let layout = XyLayout {
            scenario: &scenario,
            controllers,
            axes: [*lx, *ly],
        };
        for s in sinks.iter_mut() {
            s.begin(&layout)?;
        }
    }
    let info = loop_info(&axes[0]);
    let mut metrics = MetricsPair::with_capacity(info.period_s, n, info.ts)?;
    let mut contour_acc = ContourAccumulator::new(&scenario.contour, scenario.sample_rate_hz)?;
    let rows = match recording.trace_every {
        Some(every) => n.div_ceil(every) as usize,
        None => 0,
    };
    let mut contour_trace = Vec::new();
    if recording.trace_every.is_some() {
        for s in &CONTOUR_SIGNALS {
            let mut col = Vec::new();
            col.try_reserve_exact(rows)
                .map_err(|_| SimError::OutOfMemory {
                    what: format!("the contour trace ({}: {rows} rows)", s.name),
                })?;
            contour_trace.push(col);
        }
    }
    let mut progress = recording.progress;
    let every = recording.trace_every.unwrap_or(1);
    let (ts, geometry, contour, coupling) = (
        scenario.sample_time(),
        scenario.geometry,
        scenario.contour,
        controllers.cross_coupled.then_some(scenario.cross_coupling),
    );
    let [wx, wy] = [ctrls[0].width(), ctrls[1].width()];
    let (px, rest) = plants.split_at_mut(1);
    let (dx, dr) = dists.split_at_mut(1);
    let mut ax = Axis::new(&axes[0], &mut px[0], &mut dx[0], wx, geometry.encoder_x());
    let mut ay = Axis::new(&axes[1], &mut rest[0], &mut dr[0], wy, geometry.encoder_y());
    let (cx, cr) = ctrls.split_at_mut(1);
    let (cx, cy) = (cx[0].as_mut(), cr[0].as_mut());
    let mut lx = [0.0_f64; LOOP_SIGNALS.len()];
    let mut ly = [0.0_f64; LOOP_SIGNALS.len()];
    let mut lc = [0.0_f64; CONTOUR_SIGNALS.len()];
    for k in 0..n {
        let t = scenario.time(k);
        let d = contour.eval(t);
        let mx = ax.measure(k);
        let my = ay.measure(k);
        let mut ux = ax.control(cx, &input(t, &mx, &d.x));
        let mut uy = ay.control(cy, &input(t, &my, &d.y));
        let mut eps_hat = 0.0;
        if let Some(cc) = &coupling {
            let (e, du) = cc.correction(&d, [mx.y, my.y], [mx.v, my.v]);
            eps_hat = e;
            ux += du[0];
            uy += du[1];
        }
        let (dist_x, applied_x) = ax.advance(ux, t, ts);
        let (dist_y, applied_y) = ay.advance(uy, t, ts);
        write_loop_values(&mut lx, t, &d.x, &mx, dist_x, applied_x);
        write_loop_values(&mut ly, t, &d.y, &my, dist_y, applied_y);
        let p = geometry.tool(mx.x1, my.x1);
        let eps = contour.error(p, t);
        metrics.push(t, [lx[li::E1], ly[li::E1]], [ux, uy]);
        contour_acc.push(t, d.phase, p, eps, lx[li::E1], ly[li::E1]);
        if let Some(tr) = traces[0].as_mut() {
            tr.sample(k, &lx, &ax.control, &ax.faults)?;
        }
        if let Some(tr) = traces[1].as_mut() {
            tr.sample(k, &ly, &ay.control, &ay.faults)?;
        }
        let keep = !contour_trace.is_empty() && k % every == 0;
        if keep || !sinks.is_empty() {
            lc[ci::T] = t;
            lc[ci::X_TOOL] = p[0];
            lc[ci::Y_TOOL] = p[1];
            lc[ci::X_D] = d.x.y_d;
            lc[ci::Y_D] = d.y.y_d;
            lc[ci::CONTOUR_ERROR] = eps;
            lc[ci::PHASE] = d.phase;
            lc[ci::EPS_HAT] = eps_hat;
        }
        if keep {
            for (col, &v) in contour_trace.iter_mut().zip(&lc) {
                col.push(v);
            }
        }
        for s in sinks.iter_mut() {
            let axes = [
                AxisSample {
                    loop_values: &lx,
                    control: &ax.control,
                    faults: &ax.faults,
                },
                AxisSample {
                    loop_values: &ly,
                    control: &ay.control,
                    faults: &ay.faults,
                },
            ];
            s.sample(k, axes, &lc)?;
        }
        if k % 1000 == 999 {
            if let Some(p) = progress.as_mut() {
                if !p(k + 1, n) {
                    return Err(SimError::Interrupted { at_sample: k + 1 });
                }
            }
        }
    }
    for s in sinks.iter_mut() {
        s.end()?;
    }
    let (cx_counts, cx_faults) = (ax.counts, ax.fault_counts());
    let (cy_counts, cy_faults) = (ay.counts, ay.fault_counts());
    let [mx, my] = metrics.finish()?;
    let mut traces = traces
        .into_iter()
        .map(|t| t.map(TraceSink::into_trace).unwrap_or_default());
    let mut settings = settings.into_iter();
    let (Some(sx), Some(sy), Some(tx), Some(ty)) = (
        settings.next(),
        settings.next(),
        traces.next(),
        traces.next(),
    ) else {
        return Err(SimError::EmptyInput);
    };
    Ok(XyRunResult {
        x: XyAxisResult {
            settings: sx,
            metrics: mx,
            counts: cx_counts,
            faults: cx_faults,
            trace: tx,
            signals: cx.signals(),
            estimate: cx.estimate(),
        },
        y: XyAxisResult {
            settings: sy,
            metrics: my,
            counts: cy_counts,
            faults: cy_faults,
            trace: ty,
            signals: cy.signals(),
            estimate: cy.estimate(),
        },
        contour: contour_acc.finish(),
        contour_trace,
        samples: n,
        controllers,
        scenario,
    })
}
