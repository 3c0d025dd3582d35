//! One axis of the closed loop: its plant side (plant and sensors, or system (1)), its
//! disturbances and its fault schedule, stepped one sample at a time against a controller.
//!
//! The single-axis loop ([`run_with`](crate::run_with)) runs one [`Axis`]; the X-Y loop
//! ([`run_xy`](crate::run_xy)) runs two, sample by sample, through the same three steps: so the
//! two loops are one loop, and with the Y axis at rest the X axis of an X-Y run is the
//! single-axis run bit for bit (tested in `tests/sim/xy.rs`).
//!
//! Sample `k` (docs/model.md § Sampling): [`Axis::measure`] reads the sensors at `t_k` (with the
//! axis's reading faults, and the encoder map of an X-Y stage), [`Axis::control`] steps the
//! controller (unless a `missed-samples` fault holds it), [`Axis::advance`] evaluates the
//! disturbance at `t_k`, clips the input to an active `actuator-limit` and integrates the plant
//! over `[t_k, t_k+1)`. [`Axis::step`] does all three and writes the
//! [`LOOP_SIGNALS`](crate::LOOP_SIGNALS) values of the sample.

use arrc_core::{MotorInput, Status};

use crate::controllers::SimController;
use crate::error::Result;
use crate::scenario::Scenario;
use crate::signals::loop_index as li;
use crate::world::disturbance::DisturbanceSet;
use crate::world::faults::{ActiveFaults, FaultCounts, FaultSchedule};
use crate::world::first_order::{first_order_reading, FirstOrderPlant};
use crate::world::plant::Plant;
use crate::world::reference::ReferencePoint;
use crate::world::sensors::Sensors;
use crate::world::system::System;
use crate::world::xy::EncoderMap;

/// The plant side of the loop: the motor with its sensors, or system (1).
pub(crate) enum PlantSide {
    Motor(Box<Plant>, Box<Sensors>),
    FirstOrder(FirstOrderPlant),
}

impl PlantSide {
    pub(crate) fn new(scenario: &Scenario) -> Result<Self> {
        Ok(match scenario.system {
            System::Motor => PlantSide::Motor(
                Box::new(scenario.build_plant()?),
                Box::new(scenario.build_sensors()?),
            ),
            System::FirstOrder => PlantSide::FirstOrder(scenario.build_first_order()?),
        })
    }

    /// `(x1, x2, y, v)` at the start of the sample, with the reading faults of `faults`; the
    /// encoder reads `encoder.read(x1)` (the position itself on a single axis). Inlined into
    /// both loops (the X-Y loop calls it twice a sample).
    #[inline(always)]
    fn measure(
        &mut self,
        faults: &ActiveFaults,
        stuck: &mut Option<f64>,
        encoder: &EncoderMap,
    ) -> (f64, f64, f64, f64) {
        match self {
            PlantSide::Motor(p, s) => {
                let (x1, x2) = (p.x1(), p.x2());
                let m = s.measure_faulty(encoder.read(x1), faults);
                (x1, x2, m.y, m.v)
            }
            PlantSide::FirstOrder(p) => {
                // No encoder: the faults act on y = x directly (see crate::world::faults).
                let x = p.x();
                let (y, v) = first_order_reading(x, faults, stuck);
                (x, 0.0, y, v)
            }
        }
    }

    /// Integrates one sample; returns the input applied.
    fn step(&mut self, u: f64, d: f64, ts: f64) -> f64 {
        match self {
            PlantSide::Motor(p, _) => p.step(u, d, ts).u_applied,
            PlantSide::FirstOrder(p) => p.step(u, d, ts).u_applied,
        }
    }
}

/// What the controller's status reported over a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StatusCounts {
    /// Samples the controller held because of a non-finite input.
    pub held: u64,
    /// Samples whose output the controller clamped to its `u_max`.
    pub saturated: u64,
    /// Samples whose reading the controller rejected ([`Status::Rejected`]).
    pub rejected: u64,
}

/// The measurement of one sample, taken at `t_k` before the plant moves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Measured {
    /// True position x1, m.
    pub x1: f64,
    /// True velocity x2, m/s.
    pub x2: f64,
    /// Measured position, m.
    pub y: f64,
    /// Estimated velocity, m/s.
    pub v: f64,
}

/// One axis of the loop, borrowing its plant side and disturbances (see the module docs).
pub(crate) struct Axis<'a> {
    plant: &'a mut PlantSide,
    dist: &'a mut DisturbanceSet,
    schedule: FaultSchedule,
    stuck: Option<f64>,
    encoder: EncoderMap,
    /// The controller's output, signals and estimate of the last step (held while a
    /// `missed-samples` fault is active).
    pub control: Vec<f64>,
    /// The faults active at the current sample.
    pub faults: ActiveFaults,
    /// The controller's status counts.
    pub counts: StatusCounts,
}

impl<'a> Axis<'a> {
    /// The axis of `scenario` (its faults), on `plant` and `dist`, for a controller writing
    /// `width` values a sample, its encoder reading through `encoder`.
    pub fn new(
        scenario: &Scenario,
        plant: &'a mut PlantSide,
        dist: &'a mut DisturbanceSet,
        width: usize,
        encoder: EncoderMap,
    ) -> Self {
        Self {
            plant,
            dist,
            schedule: FaultSchedule::new(&scenario.faults, scenario.sample_rate_hz),
            stuck: None,
            encoder,
            control: vec![0.0_f64; width],
            faults: ActiveFaults::default(),
            counts: StatusCounts::default(),
        }
    }

    /// The faults of sample `k` (call once per sample) and the measurement at `t_k`.
    #[inline(always)]
    pub fn measure(&mut self, k: u64) -> Measured {
        self.faults = if self.schedule.is_empty() {
            ActiveFaults::default()
        } else {
            self.schedule.at(k)
        };
        let (x1, x2, y, v) = self
            .plant
            .measure(&self.faults, &mut self.stuck, &self.encoder);
        Measured { x1, x2, y, v }
    }

    /// Steps `ctrl` on `input` unless a `missed-samples` fault holds its output; returns `u`.
    #[inline(always)]
    pub fn control(&mut self, ctrl: &mut dyn SimController, input: &MotorInput<f64>) -> f64 {
        if !self.faults.missed {
            match ctrl.step(input, &mut self.control) {
                Status::HeldNonFinite => self.counts.held += 1,
                Status::Ok => {}
                Status::Saturated => self.counts.saturated += 1,
                Status::Rejected => self.counts.rejected += 1,
            }
        }
        self.control.first().copied().unwrap_or(0.0)
    }

    /// The disturbance at `t`, then the plant over one sample with `u` (clipped to an active
    /// `actuator-limit`); returns `(d, u_applied)`.
    #[inline(always)]
    pub fn advance(&mut self, u: f64, t: f64, ts: f64) -> (f64, f64) {
        let d = self.dist.value(t);
        let u_plant = match self.faults.u_max {
            Some(m) if u > m => m,
            Some(m) if u < -m => -m,
            _ => u,
        };
        (d, self.plant.step(u_plant, d, ts))
    }

    /// One whole sample `k` at `t` with the reference `r`: [`Axis::measure`],
    /// [`Axis::control`], [`Axis::advance`]; writes the [`LOOP_SIGNALS`](crate::LOOP_SIGNALS)
    /// values into `lv` and returns `u`.
    #[inline]
    pub fn step(
        &mut self,
        ctrl: &mut dyn SimController,
        k: u64,
        t: f64,
        r: &ReferencePoint,
        ts: f64,
        lv: &mut [f64],
    ) -> f64 {
        let m = self.measure(k);
        let u = self.control(ctrl, &input(t, &m, r));
        let (d, u_applied) = self.advance(u, t, ts);
        write_loop_values(lv, t, r, &m, d, u_applied);
        u
    }

    /// The samples affected by each kind of the axis's faults.
    pub fn fault_counts(&self) -> FaultCounts {
        self.schedule.counts()
    }
}

/// The controller's input of a sample.
#[inline]
pub(crate) fn input(t: f64, m: &Measured, r: &ReferencePoint) -> MotorInput<f64> {
    MotorInput {
        t,
        y: m.y,
        v: m.v,
        y_d: r.y_d,
        v_d: r.v_d,
        a_d: r.a_d,
    }
}

/// The [`LOOP_SIGNALS`](crate::LOOP_SIGNALS) values of a sample (`lv` has their length).
#[inline]
pub(crate) fn write_loop_values(
    lv: &mut [f64],
    t: f64,
    r: &ReferencePoint,
    m: &Measured,
    d: f64,
    u_applied: f64,
) {
    if let Some(lv) = lv.get_mut(..=li::U_APPLIED) {
        lv[li::T] = t;
        lv[li::Y_D] = r.y_d;
        lv[li::V_D] = r.v_d;
        lv[li::A_D] = r.a_d;
        lv[li::Y] = m.y;
        lv[li::V] = m.v;
        lv[li::X1] = m.x1;
        lv[li::X2] = m.x2;
        lv[li::E1] = m.x1 - r.y_d;
        lv[li::D] = d;
        lv[li::U_APPLIED] = u_applied;
    }
}
