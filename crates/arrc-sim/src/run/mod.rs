//! One run: the closed loop and the sinks each sample is handed
//! to (the online metrics, the in-memory trace, the MCAP log).

pub(crate) mod closed_loop;
pub(crate) mod log_sink;
pub(crate) mod metrics;
pub(crate) mod sink;
pub(crate) mod trace;

pub use closed_loop::*;
pub use log_sink::*;
pub use metrics::*;
pub use sink::*;
pub use trace::*;
