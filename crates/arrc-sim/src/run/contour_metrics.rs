//! The contouring metrics of an X-Y run (docs/model.md § Contour metrics), computed online per
//! revolution from the tool's **true** position, and for a circle the figures of the circular
//! test (ISO 230-4):
//!
//! * revolution `j`: the samples whose contour phase (revolutions done, from the smooth start)
//!   is in `[j, j + 1)`; it is complete when a later sample exists (the run's last revolution
//!   may be partial);
//! * per revolution: max |ε| and RMS ε of the contour error ε, max |e_x| and max |e_y| of the
//!   axes' tracking errors `x1 − y_d` (axis coordinates);
//! * circles only:
//!   - **circular deviation** G (ISO 230-4 "circular deviation"): the range `max r − min r` of
//!     the radii about the least-squares circle's centre (the algebraic Kåsa fit, equal to the
//!     geometric least-squares circle to second order in the deviations);
//!   - **radial deviation** (ISO 230-4 "radial deviation", about the nominal centre): the
//!     largest and smallest `r − R`, with r about the nominal centre;
//!   - **reversal spikes** (ISO 230-4 "reversal spike", one per axis reversal): at 0° and 180°
//!     (about the nominal centre, from +X, CCW) the X axis reverses, at 90° and 270° the Y axis;
//!     the spike is the contour error within ±5° of the reversal that lies farthest from the
//!     revolution's median contour error, minus that median (signed: positive outwards);
//!   - the **radial profile**: the mean radial deviation in 360 bins of 1°, kept for the first
//!     and the last complete revolution; [`circular_hysteresis`] of a CW and a CCW run (ISO
//!     230-4 "circular hysteresis") is the largest difference of their last profiles over the
//!     bins both have.

use serde::{Deserialize, Serialize};

use crate::controllers::MAX_MEMORY;
use crate::error::{Result, SimError};
use crate::world::contour::Contour;

/// Half-width of the window about each axis reversal, degrees.
pub const REVERSAL_WINDOW_DEG: f64 = 5.0;
/// Number of bins of a radial profile (1° each).
pub const PROFILE_BINS: usize = 360;

/// The circular-test figures of one revolution of a circle (see the module docs), m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CircleFigures {
    /// The least-squares circle's centre, m.
    pub lsq_centre: [f64; 2],
    /// Circular deviation: range of the radii about the least-squares centre, m.
    pub circular_deviation: f64,
    /// Largest radial deviation `r − R` about the nominal centre, m.
    pub radial_max: f64,
    /// Smallest radial deviation `r − R` about the nominal centre, m.
    pub radial_min: f64,
    /// Reversal spikes at 0° (X), 90° (Y), 180° (X), 270° (Y), against the median, m.
    pub reversal_spikes: [f64; 4],
    /// The revolution's median contour error, m.
    pub median_error: f64,
}

impl CircleFigures {
    /// The reversal spike of largest magnitude (signed), m.
    pub fn largest_spike(&self) -> f64 {
        self.reversal_spikes
            .iter()
            .copied()
            .fold(0.0, |a, s| if s.abs() > a.abs() { s } else { a })
    }
}

/// The metrics of one revolution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RevolutionMetrics {
    /// Revolution index j, from 0.
    pub index: usize,
    /// Time of its first sample, s.
    pub start_time: f64,
    /// Number of samples.
    pub samples: usize,
    /// Whether it is complete.
    pub complete: bool,
    /// max |ε|, m.
    pub max_contour_error: f64,
    /// RMS ε, m.
    pub rms_contour_error: f64,
    /// max |e_x| (X axis tracking error), m.
    pub max_e_x: f64,
    /// max |e_y|, m.
    pub max_e_y: f64,
    /// The circular-test figures (circles only).
    pub circle: Option<CircleFigures>,
}

/// The contour metrics of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContourMetrics {
    /// One entry per revolution (the last possibly partial).
    pub per_revolution: Vec<RevolutionMetrics>,
    /// Radial profile (mean `r − R` per 1° bin from +X, CCW; NaN where no sample fell) of the
    /// first complete revolution (circles only), m.
    pub first_profile: Option<Vec<f64>>,
    /// Radial profile of the last complete revolution (circles only), m.
    pub last_profile: Option<Vec<f64>>,
}

/// Circular hysteresis of two runs of the same circle (CW and CCW): the largest difference of
/// their last complete revolutions' radial profiles over the bins both have, m; `None` when
/// either has no profile.
pub fn circular_hysteresis(cw: &ContourMetrics, ccw: &ContourMetrics) -> Option<f64> {
    let (a, b) = (cw.last_profile.as_ref()?, ccw.last_profile.as_ref()?);
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (x - y).abs())
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))))
}

/// One sample of the current revolution (circles).
#[derive(Debug, Clone, Copy)]
struct CircleSample {
    /// Position relative to the nominal centre, m.
    rel: [f64; 2],
    /// Contour error (= radial deviation about the nominal centre), m.
    error: f64,
}

/// The angle of `rel` about the circle's centre in `[0, 360)` degrees, from `atan2`: the
/// definition the figures follow.
#[inline]
fn atan2_deg(rel: [f64; 2]) -> f64 {
    let a = rel[1].atan2(rel[0]).to_degrees();
    if a < 0.0 {
        a + 360.0
    } else {
        a
    }
}

/// The angle of a sample about the circle's centre, for the figures.
///
/// The figures read two things of an angle `a = atan2(Δy, Δx)` in degrees (mapped to
/// `[0, 360)`, [`atan2_deg`]): its 1° bin `⌊a⌋` (the radial profile) and whether it is within
/// [`REVERSAL_WINDOW_DEG`] of an axis reversal (the spikes); the bounds of both are whole
/// degrees, so both are decided by cross products with the rays at whole degrees wherever the
/// sample is farther from a bound than `atan2`'s rounding, and `atan2` is taken only where it
/// is not (within 1e-9 rad of a bound), where the position is not finite or within 1e-141 m
/// of the centre, and (for the bin) after a jump of more than one bin:
///
/// * [`BinRays::bin`]: the bin, by two cross products with the bin's bounding rays (the
///   bin of the previous sample or a neighbour: the tool moves a fraction of a degree a
///   sample);
/// * [`window`]: the reversal window, by one cross product with the ray at 5° of the
///   position folded into the first octant.
#[derive(Debug)]
struct BinRays {
    /// `(cos k°, sin k°)` for k = 0..=360.
    rays: Vec<[f64; 2]>,
    /// The bin of the last sample.
    bin: usize,
}

/// The reversal (0: 0°, 1: 90°, 2: 180°, 3: 270°) within [`REVERSAL_WINDOW_DEG`] of the angle
/// `a` in `[0, 360]` degrees, if any: the distance to the nearest multiple of 90° (around the
/// circle), the only one that can be within 5° (the others are 45° away or more).
#[inline]
fn reversal_window(a: f64) -> Option<usize> {
    // The nearest multiple of 90° (`as` truncates; NaN: 0), but for a tie at 45° + k·90°, far
    // from every window.
    let i = ((a * (1.0 / 90.0) + 0.5) as usize) % 4;
    let mut d = (a - 90.0 * i as f64).abs();
    if d > 180.0 {
        d = 360.0 - d;
    }
    (d <= REVERSAL_WINDOW_DEG).then_some(i)
}

impl BinRays {
    fn new() -> Self {
        Self {
            rays: (0..=PROFILE_BINS)
                .map(|k| {
                    let (s, c) = (k as f64).to_radians().sin_cos();
                    [c, s]
                })
                .collect(),
            bin: 0,
        }
    }

    /// No rays (not a circle).
    fn none() -> Self {
        Self {
            rays: Vec::new(),
            bin: 0,
        }
    }

    /// The 1° bin of `rel`, `⌊atan2_deg(rel)⌋` (359 for 360, 0 for NaN; see the type's docs).
    #[inline]
    fn bin(&mut self, rel: [f64; 2]) -> usize {
        match self.bin_by_rays(rel) {
            Some(k) => k,
            None => {
                self.bin = (atan2_deg(rel).floor() as usize).min(PROFILE_BINS - 1);
                self.bin
            }
        }
    }

    /// The bin `k` that `rel` is inside by more than 1e-9 rad, among the last sample's bin and
    /// its neighbours, if any.
    #[inline]
    fn bin_by_rays(&mut self, rel: [f64; 2]) -> Option<usize> {
        // |rel| ≤ |Δx| + |Δy|: a cross product above `margin` is an angle above 1e-9 rad,
        // 10⁴ times the error of `atan2`, of the conversion to degrees and of the rays.
        let margin = 1e-9 * (rel[0].abs() + rel[1].abs());
        if margin > 1e-150 {
            let k = self.bin;
            if self.inside(k, rel, margin) {
                return Some(k);
            }
            let n = PROFILE_BINS;
            for k in [
                if k + 1 == n { 0 } else { k + 1 },
                if k == 0 { n - 1 } else { k - 1 },
            ] {
                if self.inside(k, rel, margin) {
                    self.bin = k;
                    return Some(k);
                }
            }
        }
        None
    }

    /// Whether `rel` is inside bin `k` by more than `margin` from both its rays.
    #[inline]
    fn inside(&self, k: usize, rel: [f64; 2], margin: f64) -> bool {
        self.bounds(k)
            .is_some_and(|[a, b]| between(a, b, rel, margin))
    }

    /// The rays that bound bin `k` (`None` beyond the last bin or without rays).
    #[inline]
    fn bounds(&self, k: usize) -> Option<[[f64; 2]; 2]> {
        match (self.rays.get(k), self.rays.get(k + 1)) {
            (Some(&a), Some(&b)) => Some([a, b]),
            _ => None,
        }
    }

    /// The ray at [`REVERSAL_WINDOW_DEG`], `(cos, sin)`, for [`window`] (NaN without rays:
    /// [`window`] then takes `atan2`).
    fn window_ray(&self) -> [f64; 2] {
        self.rays
            .get(REVERSAL_WINDOW_DEG as usize)
            .copied()
            .unwrap_or([f64::NAN; 2])
    }

    /// The radial profile of `samples` (see [`ContourMetrics::first_profile`]).
    fn profile(&mut self, samples: &[CircleSample]) -> Vec<f64> {
        let mut sum = vec![0.0; PROFILE_BINS];
        let mut count = vec![0u32; PROFILE_BINS];
        // The last sample's bin and its rays, in locals ([`BinRays::bin`] with its first test
        // inlined: the tool stays some 28 samples in a bin at 10 kHz and 1 rev/s).
        let (mut k, mut rays) = (self.bin, self.bounds(self.bin));
        for s in samples {
            let margin = 1e-9 * (s.rel[0].abs() + s.rel[1].abs());
            let bin = match rays {
                Some([a, b]) if margin > 1e-150 && between(a, b, s.rel, margin) => k,
                _ => {
                    k = self.bin(s.rel);
                    rays = self.bounds(k);
                    k
                }
            };
            if let (Some(sum), Some(count)) = (sum.get_mut(bin), count.get_mut(bin)) {
                *sum += s.error;
                *count += 1;
            }
        }
        sum.iter()
            .zip(&count)
            .map(|(s, &c)| if c > 0 { s / f64::from(c) } else { f64::NAN })
            .collect()
    }
}

/// Whether `rel` is on the left of ray `a` and the right of ray `b` by more than `margin`.
#[inline]
fn between(a: [f64; 2], b: [f64; 2], rel: [f64; 2], margin: f64) -> bool {
    a[0] * rel[1] - a[1] * rel[0] > margin && rel[0] * b[1] - rel[1] * b[0] > margin
}

/// `reversal_window(atan2_deg(rel))`, by one cross product with `ray` ([`BinRays::window_ray`])
/// where `rel` is farther than 1e-9 rad from a window's bound (see [`BinRays`]'s docs).
#[inline]
fn window([c, s]: [f64; 2], rel: [f64; 2]) -> Option<usize> {
    let (ax, ay) = (rel[0].abs(), rel[1].abs());
    let margin = 1e-9 * (ax + ay);
    if margin > 1e-150 {
        // Folded into the first octant, `(major, minor)` is at the angle from the nearer
        // axis direction (0°, 90°, 180° or 270°), and its cross product with the ray at 5°,
        // `c·minor − s·major`, is |rel|·sin(that angle − 5°). It is the smaller of the two
        // folds' (they differ by (c + s)·|ax − ay|); where rounding could order them the
        // other way (ax ≈ ay, at 45°), both are far above `margin`. An infinite coordinate
        // makes `margin` infinite, and then neither test below holds: `atan2` decides.
        let (by_x, by_y) = (c * ay - s * ax, c * ax - s * ay);
        let side = if by_x < by_y { by_x } else { by_y };
        if side > margin {
            return None;
        }
        if side < -margin {
            return Some(if ax >= ay {
                if rel[0] > 0.0 {
                    0
                } else {
                    2
                }
            } else if rel[1] > 0.0 {
                1
            } else {
                3
            });
        }
    }
    reversal_window(atan2_deg(rel))
}

/// The sums of the Kåsa fit's normal equations ([`kasa_centre`]): each distinct entry once
/// (the matrix is symmetric), in the order of the points.
#[derive(Debug, Default)]
struct KasaSums {
    /// Σ x², Σ xy, Σ y², Σ x, Σ y, and n (set by [`kasa_centre`] from its count).
    xx: f64,
    xy: f64,
    yy: f64,
    x: f64,
    y: f64,
    n: f64,
    /// Σ x·ρ, Σ y·ρ, Σ ρ with ρ = −(x² + y²).
    x_rho: f64,
    y_rho: f64,
    rho: f64,
}

impl KasaSums {
    /// Adds the point `p`.
    #[inline]
    fn add(&mut self, p: [f64; 2]) {
        let rho = -(p[0] * p[0] + p[1] * p[1]);
        self.xx += p[0] * p[0];
        self.xy += p[0] * p[1];
        self.yy += p[1] * p[1];
        self.x += p[0];
        self.y += p[1];
        self.x_rho += p[0] * rho;
        self.y_rho += p[1] * rho;
        self.rho += rho;
    }

    /// The fit's centre; `None` when the points are collinear.
    fn centre(&self) -> Option<[f64; 2]> {
        // Normal equations of [x y 1]·[D E F]ᵀ = ρ.
        let a = [
            [self.xx, self.xy, self.x],
            [self.xy, self.yy, self.y],
            [self.x, self.y, self.n],
        ];
        let sol = solve3(a, [self.x_rho, self.y_rho, self.rho])?;
        Some([-0.5 * sol[0], -0.5 * sol[1]])
    }
}

/// The online accumulator of [`ContourMetrics`].
///
/// Per sample it keeps the revolution's statistics and (circles) the sample; the figures are
/// computed when the revolution closes, in a pass for the Kåsa fit, one over its samples
/// (which also keeps the errors within a bracket of the median taken from every 16th error)
/// and a selection for the median among those. The radial profiles (which need every sample's
/// 1° bin) are computed only for the two revolutions that have one: the first complete
/// revolution, at its close, and the last, at [`ContourAccumulator::finish`] (the latest
/// complete revolution's samples are kept until then, by swapping buffers, not copying).
#[derive(Debug)]
pub struct ContourAccumulator {
    circle: Option<([f64; 2], f64)>,
    rays: BinRays,
    current: Option<usize>,
    /// The phases of the current revolution, `[from, until)` (empty before the first sample).
    from: f64,
    until: f64,
    start_time: f64,
    samples: usize,
    max_err: f64,
    sum_sq: f64,
    max_ex: f64,
    max_ey: f64,
    /// Samples a revolution kept (circles), at most.
    cap: usize,
    buffer: Vec<CircleSample>,
    /// The latest complete revolution after the first (its profile may be the last one).
    latest: Vec<CircleSample>,
    latest_pending: bool,
    /// The errors within the median's bracket as [`total_order_key`]s (all of them when the
    /// bracket misses), for the median: `cap` long, written in place, so that the figures'
    /// pass calls nothing (a call there would spill its accumulators).
    keys: Vec<u64>,
    /// Every [`MEDIAN_SAMPLE_STRIDE`]-th error's key, for the bracket ([`median_bracket`]).
    sample_keys: Vec<u64>,
    /// The samples within a reversal window: (index in `buffer`, window); `cap` long, as
    /// `keys`.
    windowed: Vec<(u32, u8)>,
    out: ContourMetrics,
}

/// `e` as an unsigned integer whose order is [`f64::total_cmp`]'s: the sign bit set for a
/// positive value, every bit flipped for a negative one.
#[inline]
fn total_order_key(e: f64) -> u64 {
    let bits = e.to_bits();
    bits ^ (((bits as i64 >> 63) as u64) | (1 << 63))
}

/// The inverse of [`total_order_key`].
#[inline]
fn from_total_order_key(k: u64) -> f64 {
    f64::from_bits(k ^ (((!k as i64 >> 63) as u64) | (1 << 63)))
}

impl ContourAccumulator {
    /// For a run of `contour` sampled at `sample_rate_hz` (circles keep the current
    /// revolution's samples, as many as its longest revolution holds
    /// ([`Contour::longest_revolution`]: the first, with the smooth start), refused beyond
    /// [`MAX_MEMORY`], and from the second complete revolution on the latest complete one's,
    /// for its profile).
    pub fn new(contour: &Contour, sample_rate_hz: f64) -> Result<Self> {
        let circle = contour.circle();
        let cap = if circle.is_some() {
            let n = (contour.longest_revolution() * sample_rate_hz).ceil() + 1.0;
            if n.is_nan() || n > MAX_MEMORY as f64 {
                return Err(SimError::Inconsistent {
                    field: "contour.period".into(),
                    reason: format!(
                        "{n} samples in the longest revolution (the first: the period and half \
                         the smooth start, contour.ramp_s); the circular test keeps at most \
                         {MAX_MEMORY}"
                    ),
                });
            }
            n as usize
        } else {
            0
        };
        let oom = |_| SimError::OutOfMemory {
            what: format!("the circular test's revolution ({cap} samples)"),
        };
        let (mut buffer, latest) = (Vec::new(), Vec::new());
        let (mut keys, mut sample_keys, mut windowed) = (Vec::new(), Vec::new(), Vec::new());
        buffer.try_reserve_exact(cap).map_err(oom)?;
        keys.try_reserve_exact(cap).map_err(oom)?;
        keys.resize(cap, 0);
        sample_keys
            .try_reserve_exact(cap.div_ceil(MEDIAN_SAMPLE_STRIDE))
            .map_err(oom)?;
        windowed.try_reserve_exact(cap).map_err(oom)?;
        windowed.resize(cap, (0, 0));
        Ok(Self {
            circle,
            rays: if circle.is_some() {
                BinRays::new()
            } else {
                BinRays::none()
            },
            current: None,
            from: f64::INFINITY,
            until: f64::NEG_INFINITY,
            start_time: 0.0,
            samples: 0,
            max_err: 0.0,
            sum_sq: 0.0,
            max_ex: 0.0,
            max_ey: 0.0,
            cap,
            buffer,
            latest,
            latest_pending: false,
            keys,
            sample_keys,
            windowed,
            out: ContourMetrics {
                per_revolution: Vec::new(),
                first_profile: None,
                last_profile: None,
            },
        })
    }

    /// One sample: time, contour phase (revolutions), the tool's true position, its contour
    /// error, and the axes' tracking errors.
    #[inline(always)]
    pub fn push(&mut self, t: f64, phase: f64, p: [f64; 2], error: f64, e_x: f64, e_y: f64) {
        if !(phase >= self.from && phase < self.until) {
            self.next_revolution(phase, t);
        }
        self.samples += 1;
        // The maxima by comparisons, which pass over a NaN as `f64::max` does (the maxima
        // start at +0 and hold magnitudes, so no tie of ±0 can make them differ).
        let (ae, ax, ay) = (error.abs(), e_x.abs(), e_y.abs());
        if ae > self.max_err {
            self.max_err = ae;
        }
        self.sum_sq += error * error;
        if ax > self.max_ex {
            self.max_ex = ax;
        }
        if ay > self.max_ey {
            self.max_ey = ay;
        }
        if let Some((c, _)) = self.circle {
            if self.buffer.len() < self.cap {
                let rel = [p[0] - c[0], p[1] - c[1]];
                self.buffer.push(CircleSample { rel, error });
            }
        }
    }

    /// A sample at `phase`, outside `[from, until)`: closes the current revolution (if any)
    /// and starts the sample's, at time `t`, unless it is the current one.
    #[cold]
    #[inline(never)]
    fn next_revolution(&mut self, phase: f64, t: f64) {
        // `as` truncates: the floor of a phase that is not negative (NaN: 0).
        let j = phase.max(0.0) as usize;
        if self.current == Some(j) {
            return;
        }
        if self.current.is_some() {
            self.close(true);
        }
        self.current = Some(j);
        self.start_time = t;
        // The phases of revolution j (0 takes the negative ones too); empty where `j + 1` is
        // not a distinct f64, and then every sample comes here.
        (self.from, self.until) = match j {
            0 => (f64::NEG_INFINITY, 1.0),
            _ => (j as f64, (j as f64) + 1.0),
        };
    }

    fn close(&mut self, complete: bool) {
        let Some(index) = self.current else { return };
        let circle = if self.circle.is_some() {
            self.figures()
        } else {
            None
        };
        if complete && self.circle.is_some() {
            if self.out.first_profile.is_none() {
                let profile = self.rays.profile(&self.buffer);
                self.out.last_profile = Some(profile.clone());
                self.out.first_profile = Some(profile);
            } else {
                self.keep_latest();
            }
        }
        let n = self.samples.max(1) as f64;
        self.out.per_revolution.push(RevolutionMetrics {
            index,
            start_time: self.start_time,
            samples: self.samples,
            complete,
            max_contour_error: self.max_err,
            rms_contour_error: (self.sum_sq / n).sqrt(),
            max_e_x: self.max_ex,
            max_e_y: self.max_ey,
            circle,
        });
        self.samples = 0;
        self.max_err = 0.0;
        self.sum_sq = 0.0;
        self.max_ex = 0.0;
        self.max_ey = 0.0;
        self.buffer.clear();
    }

    /// Keeps the closing (complete) revolution's samples as the latest complete one, whose
    /// profile [`ContourAccumulator::finish`] computes if it is the last, by swapping them into
    /// the spare buffer, which becomes the next revolution's; without room for the spare, its
    /// profile now.
    fn keep_latest(&mut self) {
        self.latest.clear();
        if self.latest.try_reserve_exact(self.cap).is_ok() {
            std::mem::swap(&mut self.buffer, &mut self.latest);
            self.latest_pending = true;
        } else {
            self.out.last_profile = Some(self.rays.profile(&self.buffer));
            self.latest_pending = false;
        }
    }

    /// The circle figures of the buffered revolution (`None` with fewer than 3 samples).
    fn figures(&mut self) -> Option<CircleFigures> {
        let b = &self.buffer;
        if b.len() < 3 {
            return None;
        }
        let lsq = kasa_centre(b.iter().map(|s| s.rel))?;
        // A bracket of the median's key, then one pass: the squared radii about the
        // least-squares centre (the radii's range is that of their square roots: `sqrt` is
        // monotonic and correctly rounded), the radial deviations' range, the samples within
        // a reversal window, and the errors below and within the bracket.
        // The bracket's keys are `[bracket_lo, bracket_lo + span]`; without one, every key.
        let (bracket_lo, span) = match median_bracket(b, &mut self.sample_keys) {
            Some([lo, hi]) => (lo, hi - lo),
            None => (0, u64::MAX),
        };
        // `push` keeps at most `cap` samples, the length of both buffers written below.
        debug_assert!(b.len() <= self.keys.len() && b.len() <= self.windowed.len());
        let (mut below, mut in_bracket, mut in_windows) = (0, 0, 0);
        // The greatest r² as the least −r² (both a `min`, which the compiler pairs).
        let (mut sq_lo, mut neg_sq_hi) = (f64::INFINITY, f64::INFINITY);
        let (mut rmin, mut rmax) = (f64::INFINITY, f64::NEG_INFINITY);
        let ray = self.rays.window_ray();
        // The ranges by comparisons, which pass over a NaN as `f64::min` and `max` do (a tie
        // of ±0 keeps the first: the run's contour errors, `√(Δx² + Δy²) − R`, are never −0).
        for (i, s) in b.iter().enumerate() {
            let (dx, dy) = (s.rel[0] - lsq[0], s.rel[1] - lsq[1]);
            let r2 = dx * dx + dy * dy;
            if r2 < sq_lo {
                sq_lo = r2;
            }
            if -r2 < neg_sq_hi {
                neg_sq_hi = -r2;
            }
            if s.error < rmin {
                rmin = s.error;
            }
            if s.error > rmax {
                rmax = s.error;
            }
            let key = total_order_key(s.error);
            below += usize::from(key < bracket_lo);
            if key.wrapping_sub(bracket_lo) <= span {
                if let Some(k) = self.keys.get_mut(in_bracket) {
                    *k = key;
                    in_bracket += 1;
                }
            }
            if let Some(w) = window(ray, s.rel) {
                if let Some(slot) = self.windowed.get_mut(in_windows) {
                    // `i` < cap ≤ MAX_MEMORY < 2³² and `w` < 4.
                    *slot = (i as u32, w as u8);
                    in_windows += 1;
                }
            }
        }
        // The median: the error of rank `mid` in `total_cmp`'s order (the upper one of an
        // even count), selected among the bracket's when its rank is there (always without a
        // bracket: every key is then in it, none below), else among all.
        let mid = b.len() / 2;
        let (keys, rank) = match mid.checked_sub(below).filter(|&r| r < in_bracket) {
            Some(r) => (self.keys.get_mut(..in_bracket), r),
            None => {
                for (k, s) in self.keys.iter_mut().zip(b) {
                    *k = total_order_key(s.error);
                }
                (self.keys.get_mut(..b.len()), mid)
            }
        };
        let median = match keys.filter(|k| rank < k.len()) {
            Some(k) => from_total_order_key(*k.select_nth_unstable(rank).1),
            None => f64::NAN,
        };
        // Each spike sees its window's samples in order, as a pass of its own would.
        let mut spikes = [0.0_f64; 4];
        for &(i, w) in self.windowed.iter().take(in_windows) {
            if let (Some(s), Some(spike)) = (b.get(i as usize), spikes.get_mut(usize::from(w))) {
                if (s.error - median).abs() > spike.abs() {
                    *spike = s.error - median;
                }
            }
        }
        Some(CircleFigures {
            lsq_centre: [
                lsq[0] + self.circle.map_or(0.0, |c| c.0[0]),
                lsq[1] + self.circle.map_or(0.0, |c| c.0[1]),
            ],
            circular_deviation: (-neg_sq_hi).sqrt() - sq_lo.sqrt(),
            radial_max: rmax,
            radial_min: rmin,
            reversal_spikes: spikes,
            median_error: median,
        })
    }

    /// The metrics, the current revolution closed as partial (a revolution is complete only
    /// when a later sample exists).
    pub fn finish(mut self) -> ContourMetrics {
        self.close(false);
        if self.latest_pending {
            self.out.last_profile = Some(self.rays.profile(&self.latest));
        }
        self.out
    }
}

/// Every this many samples' error is in the sample of [`median_bracket`].
const MEDIAN_SAMPLE_STRIDE: usize = 16;

/// Keys ([`total_order_key`]) `[lo, hi]` that likely bracket the median of `samples`' errors:
/// the ranks `m/2 ± 2√m` of every [`MEDIAN_SAMPLE_STRIDE`]-th error (m of them, in `scratch`),
/// which miss the median only where the sample's quantiles are far from the whole's; `None`
/// for fewer than 64 (a revolution of under 1 009 samples: every error is then selected among).
fn median_bracket(samples: &[CircleSample], scratch: &mut Vec<u64>) -> Option<[u64; 2]> {
    scratch.clear();
    scratch.extend(
        samples
            .iter()
            .step_by(MEDIAN_SAMPLE_STRIDE)
            .map(|s| total_order_key(s.error)),
    );
    let m = scratch.len();
    let d = 2 * (m as f64).sqrt() as usize;
    let (lo, hi) = (m / 2 - d.min(m / 2), m / 2 + d);
    if m < 64 || hi >= m {
        return None;
    }
    let (below_hi, &mut hi_key, _) = scratch.select_nth_unstable(hi);
    // `lo` < `hi` = `below_hi.len()`.
    let (_, &mut lo_key, _) = below_hi.select_nth_unstable(lo);
    Some([lo_key, hi_key])
}

/// Centre of the algebraic (Kåsa) least-squares circle through `points`: minimises
/// `Σ (x² + y² + D x + E y + F)²`; `None` when the points are collinear.
pub fn kasa_centre(points: impl Iterator<Item = [f64; 2]>) -> Option<[f64; 2]> {
    let mut sums = KasaSums::default();
    let mut n = 0_u64;
    for p in points {
        sums.add(p);
        n += 1;
    }
    // The count as a float, exact below 2⁵³ (what a sum of ones would give).
    sums.n = n as f64;
    sums.centre()
}

/// Solves the 3×3 system by Gaussian elimination with partial pivoting.
#[allow(clippy::needless_range_loop)] // row and column indices of one matrix
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let pivot = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..3 {
            let f = a[row][col] / a[col][col];
            for k in col..3 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        let s: f64 = (i + 1..3).map(|k| a[i][k] * x[k]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CCW circle of 10 mm about `centre`, one revolution a second, with no smooth start.
    fn circle_at(centre: [f64; 2]) -> Contour {
        Contour::Circle {
            centre,
            radius: 0.01,
            period: Some(1.0),
            feed_rate: None,
            direction: crate::world::contour::Direction::Ccw,
            start_angle: 0.0,
            ramp_s: 0.0,
        }
    }

    /// Uniform noise in [-0.5, 0.5) from a xorshift generator seeded with `x`.
    fn noise_from(mut x: u64) -> impl FnMut() -> f64 {
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    #[test]
    fn kasa_finds_an_offset_circle() {
        let pts = (0..100).map(|i| {
            let a = i as f64 * 0.0628;
            [0.003 + 0.01 * a.cos(), -0.002 + 0.01 * a.sin()]
        });
        let c = kasa_centre(pts).unwrap();
        assert!((c[0] - 0.003).abs() < 1e-12 && (c[1] + 0.002).abs() < 1e-12);
        assert!(kasa_centre([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]].into_iter()).is_none());
    }

    /// The one pass gives, bit for bit, the range of the radii of every sample, the spikes of a
    /// pass per window on the angles of `atan2`, and the profile of those angles.
    #[test]
    fn the_figures_are_those_of_every_radius_and_a_pass_per_window_bit_for_bit() {
        let contour = circle_at([0.001, -0.002]);
        let n = 10_000;
        let mut acc = ContourAccumulator::new(&contour, n as f64).unwrap();
        let mut noise = noise_from(0x9e37_79b9_7f4a_7c15);
        for k in 0..n {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            let r = 0.01 + 2e-6 * (3.0 * a).sin() + 1e-7 * noise();
            let p = [0.001 + r * a.cos(), -0.002 + r * a.sin()];
            let (dx, dy) = (p[0] - 0.001, p[1] + 0.002);
            let eps = (dx * dx + dy * dy).sqrt() - 0.01;
            acc.push(k as f64 * 1e-4, k as f64 / n as f64, p, eps, 0.0, 0.0);
        }
        let b = acc.buffer.clone();
        let f = acc.figures().unwrap();
        let lsq = kasa_centre(b.iter().map(|s| s.rel)).unwrap();
        let r: Vec<f64> = b
            .iter()
            .map(|s| {
                let (dx, dy) = (s.rel[0] - lsq[0], s.rel[1] - lsq[1]);
                (dx * dx + dy * dy).sqrt()
            })
            .collect();
        let range = r.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - r.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(f.circular_deviation.to_bits(), range.to_bits());
        assert!(f.circular_deviation > 3e-6);
        // The angles of `atan2` itself, not the buffer's keys.
        let angle = |s: &CircleSample| {
            let a = s.rel[1].atan2(s.rel[0]).to_degrees();
            if a < 0.0 {
                a + 360.0
            } else {
                a
            }
        };
        let mut spikes = [0.0_f64; 4];
        for (i, spike) in spikes.iter_mut().enumerate() {
            for s in &b {
                let mut d = (angle(s) - 90.0 * i as f64).abs();
                if d > 180.0 {
                    d = 360.0 - d;
                }
                let e = s.error - f.median_error;
                if d <= REVERSAL_WINDOW_DEG && e.abs() > spike.abs() {
                    *spike = e;
                }
            }
        }
        assert_eq!(
            f.reversal_spikes.map(f64::to_bits),
            spikes.map(f64::to_bits)
        );
        assert!(spikes.iter().all(|s| *s != 0.0));
        // The profile of the keys is that of the angles.
        let mut sum = vec![0.0; PROFILE_BINS];
        let mut count = vec![0u32; PROFILE_BINS];
        for s in &b {
            let bin = (angle(s).floor() as usize).min(PROFILE_BINS - 1);
            sum[bin] += s.error;
            count[bin] += 1;
        }
        let profile: Vec<u64> = sum
            .iter()
            .zip(&count)
            .map(|(s, &c)| (s / f64::from(c)).to_bits())
            .collect();
        let keyed: Vec<u64> = acc.rays.profile(&b).iter().map(|v| v.to_bits()).collect();
        assert_eq!(keyed, profile);
        // Most samples took the cross products, not `atan2`.
        let exact = b
            .iter()
            .filter(|s| acc.rays.bin_by_rays(s.rel).is_none())
            .count();
        assert!(exact < b.len() / 10, "{exact} of {} by atan2", b.len());
    }

    /// The median is the error of rank `n / 2` in `total_cmp`'s order and the radial range
    /// that of `f64::min` and `max`, whether the bracket of every 16th error holds the median
    /// or misses it (errors whose every 16th is an outlier), for small and large revolutions,
    /// ties, infinities and NaNs of both signs.
    #[test]
    fn the_median_and_the_range_are_those_of_a_sort_whether_the_bracket_holds_or_not() {
        let contour = circle_at([0.0, 0.0]);
        let mut noise = noise_from(0x853c_49e6_748f_ea9b);
        let (mut held, mut missed) = (0, 0);
        for n in [3_usize, 4, 63, 1023, 1024, 1025, 4096, 10_001] {
            let kinds: [&dyn Fn(usize, f64) -> f64; 7] = [
                &|i, u| 2e-6 * (i as f64 * 0.01).sin() + 1e-7 * u,
                &|i, _| if i % 16 == 0 { 1e-3 } else { -1e-6 },
                &|i, u| if i % 16 == 0 { -1e-3 } else { 1e-6 * u },
                &|i, _| i as f64 * 1e-9,
                &|_, _| 5e-7,
                &|i, u| match i % 97 {
                    0 => f64::NAN,
                    1 => -f64::NAN,
                    2 => f64::INFINITY,
                    3 => f64::NEG_INFINITY,
                    _ => u * 1e-6,
                },
                &|_, u| (u * 4.0).round() * 1e-7,
            ];
            for (j, kind) in kinds.iter().enumerate() {
                let mut acc = ContourAccumulator::new(&contour, n as f64).unwrap();
                let errors: Vec<f64> = (0..n).map(|i| kind(i, noise())).collect();
                for (i, &e) in errors.iter().enumerate() {
                    let a = i as f64 / n as f64 * std::f64::consts::TAU;
                    acc.buffer.push(CircleSample {
                        rel: [0.01 * a.cos(), 0.01 * a.sin()],
                        error: e,
                    });
                }
                let mut sorted = errors.clone();
                sorted.sort_by(f64::total_cmp);
                let median = sorted[n / 2];
                let mut scratch = Vec::new();
                if let Some([lo, hi]) = median_bracket(&acc.buffer, &mut scratch) {
                    let k = total_order_key(median);
                    let below = errors.iter().filter(|e| total_order_key(**e) < lo).count();
                    let inside = (lo..=hi).contains(&k) && below <= n / 2;
                    // Where every 16th error is the outlier the bracket is the outlier's alone.
                    assert_eq!(inside, !matches!(j, 1 | 2), "n {n}, errors {j}");
                    if inside {
                        held += 1;
                    } else {
                        missed += 1;
                    }
                }
                let f = acc.figures().unwrap();
                assert_eq!(f.median_error.to_bits(), median.to_bits(), "n {n}");
                let min = errors.iter().copied().fold(f64::INFINITY, f64::min);
                let max = errors.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(f.radial_min.to_bits(), min.to_bits(), "n {n}");
                assert_eq!(f.radial_max.to_bits(), max.to_bits(), "n {n}");
            }
        }
        // A bracket for the 5 sizes of at least 1 009 samples.
        assert_eq!((held, missed), (25, 10));
    }

    /// The median's keys order the errors as `total_cmp` does, and give them back bit for bit:
    /// on random bit patterns (NaNs among them), both zeros, infinities and subnormals.
    #[test]
    fn error_keys_follow_total_cmp() {
        let mut x = 0x2545_f491_4f6c_dd1d_u64;
        let mut v: Vec<f64> = (0..2000)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                f64::from_bits(x)
            })
            .collect();
        v.extend([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            1e-310,
        ]);
        v.extend([-1e-310, 1e-6, -1e-6, f64::MIN_POSITIVE, f64::MAX, f64::MIN]);
        // Every value against the special ones and 50 others, and back.
        let others: Vec<f64> = v.iter().rev().take(63).copied().collect();
        for a in &v {
            for b in &others {
                assert_eq!(
                    total_order_key(*a).cmp(&total_order_key(*b)),
                    a.total_cmp(b),
                    "{a} {b}"
                );
            }
            assert_eq!(
                from_total_order_key(total_order_key(*a)).to_bits(),
                a.to_bits()
            );
        }
    }

    /// The first profile is the first complete revolution's and the last the last complete
    /// one's, with revolutions that differ (each revolution's radius its own), for runs that end
    /// after 1, 2, 3 and 5 complete revolutions and a partial one.
    #[test]
    fn the_profiles_are_the_first_and_the_last_complete_revolutions() {
        let n = 3600;
        for complete in [1, 2, 3, 5] {
            let mut acc = ContourAccumulator::new(&Contour::default(), n as f64).unwrap();
            for rev in 0..=complete {
                // The last revolution partial: half of it.
                let len = if rev == complete { n / 2 } else { n };
                for i in 0..len {
                    let phase = rev as f64 + (i as f64 + 0.5) / n as f64;
                    let a = phase * std::f64::consts::TAU;
                    let r = 0.01 + 1e-6 * (rev as f64 + 1.0);
                    let p = [r * a.cos(), r * a.sin()];
                    let eps = (p[0] * p[0] + p[1] * p[1]).sqrt() - 0.01;
                    acc.push(phase, phase, p, eps, 0.0, 0.0);
                }
            }
            let m = acc.finish();
            let mean = |profile: &Option<Vec<f64>>| {
                let p = profile.as_ref().unwrap();
                assert_eq!(p.len(), PROFILE_BINS);
                p.iter().sum::<f64>() / p.len() as f64
            };
            assert!((mean(&m.first_profile) - 1e-6).abs() < 1e-12, "{complete}");
            let last = 1e-6 * complete as f64;
            assert!((mean(&m.last_profile) - last).abs() < 1e-12, "{complete}");
            assert_eq!(m.per_revolution.len(), complete + 1);
            assert!(!m.per_revolution[complete].complete);
        }
    }

    /// A sample's revolution is `⌊max(phase, 0)⌋` (NaN: 0) whichever way the phase moves: the
    /// bounds kept for the current revolution find the same revolutions.
    #[test]
    fn revolutions_follow_the_floor_of_the_phase() {
        let mut acc = ContourAccumulator::new(&Contour::default(), 10.0).unwrap();
        let phases = [
            -0.5,
            0.2,
            0.99,
            1.0,
            1.5,
            0.5,
            2.0,
            f64::NAN,
            0.0,
            7.25,
            7.5,
            -3.0,
        ];
        for (k, &phase) in phases.iter().enumerate() {
            let a = k as f64;
            acc.push(
                k as f64,
                phase,
                [0.01 * a.cos(), 0.01 * a.sin()],
                0.0,
                0.0,
                0.0,
            );
        }
        let m = acc.finish();
        let got: Vec<(usize, usize)> = m
            .per_revolution
            .iter()
            .map(|r| (r.index, r.samples))
            .collect();
        assert_eq!(
            got,
            [(0, 3), (1, 2), (0, 1), (2, 1), (0, 2), (7, 2), (0, 1)]
        );
    }

    /// The bin and the reversal window of the cross products are those of the angle of
    /// `atan2`: on and beside every whole degree, after a jump, and for positions that are not
    /// finite.
    #[test]
    fn bins_and_windows_are_those_of_atan2() {
        let window_of = |a: f64| {
            (0..4).find(|&i| {
                let mut d = (a - 90.0 * i as f64).abs();
                if d > 180.0 {
                    d = 360.0 - d;
                }
                d <= REVERSAL_WINDOW_DEG
            })
        };
        let mut rays = BinRays::new();
        let mut check = |rel: [f64; 2]| {
            let a = rel[1].atan2(rel[0]).to_degrees();
            let a = if a < 0.0 { a + 360.0 } else { a };
            assert_eq!(reversal_window(a), window_of(a), "{rel:?}: angle {a}");
            assert_eq!(
                window(rays.window_ray(), rel),
                window_of(a),
                "{rel:?}: angle {a}"
            );
            // `as` takes NaN to 0.
            let bin = (a.floor() as usize).min(PROFILE_BINS - 1);
            assert_eq!(rays.bin(rel), bin, "{rel:?}: angle {a}");
        };
        let r = 0.01;
        for k in 0..3600 {
            for off in [-1e-7, -1e-12, -1e-15, 0.0, 1e-15, 1e-12, 1e-7, 0.03, 0.5] {
                let deg = f64::from(k) * 0.1 + off;
                let (s, c) = deg.to_radians().sin_cos();
                check([r * c, r * s]);
            }
        }
        for k in (0..360).rev().step_by(7) {
            let (s, c) = (f64::from(k) + 0.25).to_radians().sin_cos();
            check([r * c, r * s]);
        }
        for rel in [
            [0.0, 0.0],
            [-0.0, 0.0],
            [r, 0.0],
            [r, -0.0],
            [-r, 0.0],
            [-r, -0.0],
            [0.0, -r],
            [1e-300, 1e-300],
            [f64::INFINITY, 1.0],
            [1.0, f64::NAN],
        ] {
            check(rel);
        }
    }
}
