//! One run: the closed loop, the signal table it records, and the sinks each sample is handed
//! to (the online metrics, the in-memory trace, the MCAP log).

pub(crate) mod closed_loop;
pub(crate) mod log_sink;
pub(crate) mod metrics;
pub(crate) mod signals;
pub(crate) mod sink;
pub(crate) mod trace;

pub use closed_loop::*;
pub use log_sink::*;
pub use metrics::*;
pub use signals::*;
pub use sink::*;
pub use trace::*;
