//! The world the loop acts on: the plants (the linear motor (43), the first-order system (1)),
//! the sensors, the disturbances, the desired trajectories, the faults, and the seeded noise
//! they draw from, and the plausible range of each of their values.

pub(crate) mod contour;
pub(crate) mod disturbance;
pub(crate) mod faults;
pub(crate) mod first_order;
pub(crate) mod gaussian;
pub(crate) mod plant;
pub(crate) mod ranges;
pub(crate) mod reference;
pub(crate) mod sensors;
pub(crate) mod system;
pub(crate) mod xy;

pub use contour::*;
pub use disturbance::*;
pub use faults::*;
pub use first_order::*;
pub use gaussian::*;
pub use plant::*;
pub use reference::*;
pub use sensors::*;
pub use system::System;
pub use xy::*;
