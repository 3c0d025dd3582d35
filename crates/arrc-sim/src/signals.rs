//! The one table of recorded signals: name, unit, topic and description.
//!
//! Every view of a run follows from these tables and nothing else: the columns of a
//! [`Trace`](crate::Trace), the protobuf schemas and field names of the MCAP log, the arrays of a
//! Python `SimResult`, and the signal table in ARCHITECTURE.md.
//!
//! * [`LOOP_SIGNALS`]: what the closed loop records at every sample, whatever the controller
//!   (reference, measurement, true state, tracking error, disturbance, applied input).
//! * Each controller's own table ([`SimController::signals`](crate::SimController::signals)):
//!   its output `u` first, then the terms it computes, with its own names and units (ARC/ARRC:
//!   `u_a`, `u_s1`, `u_s2`, `xi`; DTRC: `u_r`, `u_p`, `u_i`, `u_d`; PID: `u_p`, `u_i`, `u_d`), and
//!   its estimate vector ([`Estimate`]: `theta_hat` for ARC, `phi_hat` for ARRC, none for DTRC
//!   and PID).
//!
//!   Both are logged as one message per sample on the topic [`LOOP_TOPIC`]: the loop's
//!   signals (without `t`, the log time), then the controller's, then its estimate. Their names
//!   share one namespace (as in a [`Trace`](crate::Trace)); the log refuses a name given twice.
//! * [`FAULT_SIGNALS`]: the active faults, on the topic [`FAULT_TOPIC`], only when the scenario
//!   has faults (at changes only, see there).
//! * An X-Y run logs each axis as a single-axis run does, under the axis's name
//!   ([`axis_topic`]: `/x/loop`, `/x/fault`, `/y/loop`, `/y/fault`), and [`CONTOUR_SIGNALS`]
//!   on [`CONTOUR_TOPIC`].

/// Topic of every sample in the MCAP log: [`LOOP_SIGNALS`] and the controller's signals and
/// estimate, one message a sample.
pub const LOOP_TOPIC: &str = "/loop";
/// Protobuf message of [`LOOP_TOPIC`].
pub const LOOP_MESSAGE: &str = "arrc.Loop";
/// Topic of the fault flags in the MCAP log (written only when the scenario has faults).
pub const FAULT_TOPIC: &str = "/fault";
/// Protobuf message of [`FAULT_TOPIC`].
pub const FAULT_MESSAGE: &str = "arrc.Fault";

/// One recorded scalar signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Signal {
    /// Field name (a valid Python identifier and protobuf field name).
    pub name: &'static str,
    /// SI unit (`m`, `m/s`, `V`, ...), `1` when dimensionless.
    pub unit: &'static str,
    /// What it is, citing the paper's equation where there is one.
    pub description: &'static str,
}

/// A controller's estimate vector (one row of `len` entries per sample).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Estimate {
    /// Field name (`theta_hat`, `phi_hat`).
    pub name: &'static str,
    /// Number of entries.
    pub len: usize,
    /// Unit of the entries.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
}

/// `Signal { name, unit, description }` in one line.
pub(crate) const fn sig(name: &'static str, unit: &'static str, d: &'static str) -> Signal {
    Signal {
        name,
        unit,
        description: d,
    }
}

/// Index of each signal of [`LOOP_SIGNALS`], in table order.
#[allow(missing_docs)]
pub mod loop_index {
    pub const T: usize = 0;
    pub const Y_D: usize = 1;
    pub const V_D: usize = 2;
    pub const A_D: usize = 3;
    pub const Y: usize = 4;
    pub const V: usize = 5;
    pub const X1: usize = 6;
    pub const X2: usize = 7;
    pub const E1: usize = 8;
    pub const D: usize = 9;
    pub const U_APPLIED: usize = 10;
}

/// The signals the closed loop records at every sample `t_k`, before the plant moves (the
/// order is [`loop_index`]'s).
pub const LOOP_SIGNALS: [Signal; 11] = [
    sig("t", "s", "sample time t_k = k / sample_rate_hz"),
    sig("y_d", "m", "desired position y_d (x_d on system (1))"),
    sig("v_d", "m/s", "desired velocity"),
    sig("a_d", "m/s^2", "desired acceleration"),
    sig(
        "y",
        "m",
        "measured position: 1 um encoder, plus noise when the scenario has it",
    ),
    sig(
        "v",
        "m/s",
        "estimated velocity: mean of the last backward differences of y (0 on system (1))",
    ),
    sig("x1", "m", "true position x1 (x on system (1))"),
    sig("x2", "m/s", "true velocity x2 (0 on system (1))"),
    sig(
        "e1",
        "m",
        "tracking error e1 = x1 - y_d on the true position (what the metrics use)",
    ),
    sig("d", "V", "disturbance d(x, t) of (43)"),
    sig(
        "u_applied",
        "V",
        "input applied to the plant after saturation, held over the sample",
    ),
];

/// The fields of [`FAULT_TOPIC`]: which faults ([`crate::Fault`]) are active. The topic is
/// written at changes only (the faults' windows are short and rare, so a message per sample
/// would mostly repeat zeros): at sample 0, and at each sample `k` whose active faults differ
/// from sample `k − 1`'s, as two messages: the old state stamped `t_{k−1}` and the new one
/// stamped `t_k`, so that a line plot of a flag draws a step, not a ramp. Written whatever the
/// log's `every`.
pub const FAULT_SIGNALS: [Signal; 7] = [
    sig(
        "encoder_dropout",
        "1",
        "1 while an encoder-dropout is active (readings NaN)",
    ),
    sig(
        "encoder_glitch",
        "1",
        "1 while an encoder-glitch is active (position reading offset)",
    ),
    sig(
        "sensor_stuck",
        "1",
        "1 while a sensor-stuck is active (readings frozen)",
    ),
    sig(
        "actuator_limit",
        "1",
        "1 while an actuator-limit is active (input clipped to u_max)",
    ),
    sig(
        "missed_samples",
        "1",
        "1 while the controller is not stepped (output held)",
    ),
    sig("offset_m", "m", "sum of the active glitches' offsets"),
    sig(
        "u_max",
        "V",
        "tightest active actuator limit (0 when there is none)",
    ),
];

/// Topic of an X-Y run's contour in the MCAP log: [`CONTOUR_SIGNALS`] without `t` (the log
/// time), one message a logged sample. The tool's true position (`x_tool`, `y_tool`) and the
/// desired one (`x_d`, `y_d`) are in one message, so that a plot of `y_tool` against
/// `x_tool` (Foxglove's plot panel with a custom x-axis path) draws the path.
pub const CONTOUR_TOPIC: &str = "/contour";
/// Protobuf message of [`CONTOUR_TOPIC`].
pub const CONTOUR_MESSAGE: &str = "arrc.Contour";

/// Index of each signal of [`CONTOUR_SIGNALS`], in table order.
#[allow(missing_docs)]
pub mod contour_index {
    pub const T: usize = 0;
    pub const X_TOOL: usize = 1;
    pub const Y_TOOL: usize = 2;
    pub const X_D: usize = 3;
    pub const Y_D: usize = 4;
    pub const CONTOUR_ERROR: usize = 5;
    pub const PHASE: usize = 6;
    pub const EPS_HAT: usize = 7;
}

/// What an X-Y run records at every sample besides each axis's [`LOOP_SIGNALS`] and
/// controller signals (docs/model.md § X-Y stage): the tool's path and its contour error.
pub const CONTOUR_SIGNALS: [Signal; 8] = [
    sig("t", "s", "sample time t_k = k / sample_rate_hz"),
    sig(
        "x_tool",
        "m",
        "true tool position, X (the axes' positions through the stage geometry)",
    ),
    sig("y_tool", "m", "true tool position, Y"),
    sig("x_d", "m", "desired position on the contour, X"),
    sig("y_d", "m", "desired position on the contour, Y"),
    sig(
        "contour_error",
        "m",
        "signed shortest distance of the true tool position to the contour",
    ),
    sig(
        "phase",
        "1",
        "revolutions of the contour done (from the smooth start)",
    ),
    sig(
        "eps_hat",
        "m",
        "estimated contour error of the cross-coupled PD (0 without cross-coupling)",
    ),
];

/// The topic of one axis of an X-Y run: the single-axis topic under the axis's name
/// (`/x/loop`, `/y/fault`).
pub fn axis_topic(axis: &str, topic: &str) -> String {
    format!("/{axis}{topic}")
}

/// The protobuf message of [`axis_topic`]: the single-axis message in a package named after
/// the axis (`arrc.x.Loop`), so that the two axes' schemas (of different controllers) never
/// share a name.
pub fn axis_message(axis: &str, message: &str) -> String {
    match message.rsplit_once('.') {
        Some((package, name)) => format!("{package}.{axis}.{name}"),
        None => format!("{axis}.{message}"),
    }
}

/// The position of `name` in `signals`.
pub fn position(signals: &[Signal], name: &str) -> Option<usize> {
    signals.iter().position(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_index_matches_the_table() {
        let names = [
            (loop_index::T, "t"),
            (loop_index::Y_D, "y_d"),
            (loop_index::V_D, "v_d"),
            (loop_index::A_D, "a_d"),
            (loop_index::Y, "y"),
            (loop_index::V, "v"),
            (loop_index::X1, "x1"),
            (loop_index::X2, "x2"),
            (loop_index::E1, "e1"),
            (loop_index::D, "d"),
            (loop_index::U_APPLIED, "u_applied"),
        ];
        for (i, n) in names {
            assert_eq!(LOOP_SIGNALS[i].name, n);
        }
    }
}
