//! Plants integrated inside the tests (no dependency on arrc-sim): classic RK4 with the control
//! input held over the sample (ZOH) and the disturbance evaluated continuously.

/// One RK4 step of the scalar `ẋ = f(t, x)`.
pub fn rk4_scalar(f: impl Fn(f64, f64) -> f64, t: f64, x: f64, h: f64) -> f64 {
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, x + h / 2.0 * k1);
    let k3 = f(t + h / 2.0, x + h / 2.0 * k2);
    let k4 = f(t + h, x + h * k3);
    x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// The linear motor `M ÿ = u + d(t) − B ẏ` (no friction), state `(y, v)`.
#[derive(Debug, Clone, Copy)]
pub struct Motor {
    pub m: f64,
    pub b: f64,
    pub y: f64,
    pub v: f64,
}

impl Motor {
    /// The paper's Y axis: M = 0.025 kg (V·s²/m), B = 0.1, at rest at 0.
    pub fn paper() -> Self {
        Self {
            m: 0.025,
            b: 0.1,
            y: 0.0,
            v: 0.0,
        }
    }

    /// Advances one sample `ts` with `u` held, `substeps` RK4 steps, disturbance `d(t)`.
    pub fn advance(&mut self, u: f64, d: impl Fn(f64) -> f64, t0: f64, ts: f64, substeps: usize) {
        let h = ts / substeps as f64;
        let acc = |t: f64, v: f64| (u + d(t) - self.b * v) / self.m;
        let (mut y, mut v) = (self.y, self.v);
        for i in 0..substeps {
            let t = t0 + i as f64 * h;
            let (k1y, k1v) = (v, acc(t, v));
            let (k2y, k2v) = (v + h / 2.0 * k1v, acc(t + h / 2.0, v + h / 2.0 * k1v));
            let (k3y, k3v) = (v + h / 2.0 * k2v, acc(t + h / 2.0, v + h / 2.0 * k2v));
            let (k4y, k4v) = (v + h * k3v, acc(t + h, v + h * k3v));
            y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        self.y = y;
        self.v = v;
    }
}
