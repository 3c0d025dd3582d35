//! One run: the closed loop and the sinks each sample is handed
//! to (the online metrics, the in-memory trace, the MCAP log), and the X-Y loop of two axes
//! with its contour metrics.

pub(crate) mod axis;
pub(crate) mod closed_loop;
pub(crate) mod contour_metrics;
pub(crate) mod log_sink;
pub(crate) mod metrics;
pub(crate) mod sink;
pub(crate) mod trace;
pub(crate) mod xy_loop;

pub use axis::StatusCounts;
pub use closed_loop::*;
pub use contour_metrics::*;
pub use log_sink::*;
pub use metrics::*;
pub use sink::*;
pub use trace::*;
pub use xy_loop::*;
