//! Which plant a loop runs: the linear motor (43) or the first-order system (1).

use serde::{Deserialize, Serialize};

/// The plant a scenario simulates and a controller form runs on; TOML
/// `system = "motor" | "first-order"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum System {
    /// The linear motor (43) with [`PlantParams`](crate::PlantParams) (default).
    #[default]
    Motor,
    /// The first-order system (1) with [`FirstOrderParams`](crate::FirstOrderParams).
    FirstOrder,
}

impl System {
    /// The name used in TOML (`motor`, `first-order`).
    pub fn name(self) -> &'static str {
        match self {
            System::Motor => "motor",
            System::FirstOrder => "first-order",
        }
    }
}
