//! The controllers of the paper: ARC and ARRC in motor and first-order forms, DTRC and its
//! baseline loop.

mod adaptive;
mod arc;
mod arc_first_order;
mod arrc;
mod arrc_first_order;
mod baseline;
mod dtrc;
mod dtrc_loop;
mod form;
mod guard;
mod input;
mod output;
mod repetitive;

pub use arc::{Arc, ArcParams};
pub use arc_first_order::{FirstOrderArc, FirstOrderArcParams};
pub use arrc::{Arrc, ArrcParams};
pub use arrc_first_order::{FirstOrderArrc, FirstOrderArrcParams};
pub use baseline::{Baseline, BaselineOutput, BaselineParams};
pub use dtrc::{Dtrc, DtrcParams};
pub use dtrc_loop::{DtrcLoop, DtrcOutput};
pub use input::{FirstOrderInput, MotorInput};
pub use output::{ControlOutput, Status};
