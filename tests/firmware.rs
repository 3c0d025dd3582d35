//! The controllers on an emulated Cortex-M4F equal the same controllers on the host.
//!
//! * `trajectory_file_is_current`: `examples/firmware/data/trajectory.bin` is what the host
//!   simulator's closed loops give today (`ARRC_REGEN=1 cargo test --test firmware` rewrites it).
//! * `f32_replay_follows_the_f64_simulator`: the f32 controllers of the firmware, replayed on the
//!   host from those inputs, give the simulator's f64 `u` to a stated tolerance.
//! * `firmware_in_qemu_equals_host`: builds `examples/firmware` for `thumbv7em-none-eabihf`, runs
//!   its `replay` image in `qemu-system-arm -machine mps2-an386` and asserts that every printed
//!   `u` is bit-equal to the host's. Skips with a printed `SKIPPED:` line when QEMU or the target
//!   is missing.
//!
//! The controllers and their parameters come from `examples/firmware/src/config.rs`, compiled
//! into this test and into the firmware alike.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use arrc::sim::{run, ControllerKind, Hooks, RunOptions, Scenario};

#[path = "../examples/firmware/src/config.rs"]
#[allow(dead_code)]
mod config;
use config::{Which, RECORD_BYTES};

/// Samples recorded per controller: 0.3 s at 10 kHz (the whole regulation experiment of
/// Figs. 2-4, 30 of its periods; the first 0.3 s of tracking).
const SAMPLES: usize = 3_000;

/// Bound on one QEMU run (it takes about a second).
const QEMU_TIMEOUT: Duration = Duration::from_secs(60);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn trajectory_path() -> PathBuf {
    root().join("examples/firmware/data/trajectory.bin")
}

/// The scenario whose closed loop gives the inputs of `which`.
fn scenario(which: Which) -> (&'static str, ControllerKind) {
    match which {
        Which::Arc => ("tracking", ControllerKind::Arc),
        Which::Arrc => ("regulation", ControllerKind::Arrc),
        Which::Dtrc => ("regulation", ControllerKind::Dtrc),
    }
}

/// The simulator's closed loop of `which`: its f64 trace (`t` … `a_d`, and `u`).
fn simulate(which: Which) -> arrc::sim::Trace {
    let (preset, kind) = scenario(which);
    let s = Scenario::preset(preset).unwrap_or_else(|e| panic!("preset {preset}: {e}"));
    let options = RunOptions {
        duration_s: Some(SAMPLES as f64 / s.sample_rate_hz),
        ..RunOptions::default()
    };
    let r = run(&s, kind, &options, Hooks::default()).unwrap_or_else(|e| panic!("{preset}: {e}"));
    assert_eq!(r.trace.len(), SAMPLES, "{preset} samples");
    r.trace
}

/// The trajectory file: for each controller the simulator's `y, v, y_d, v_d, a_d` as f32, and
/// `t` wrapped to the task's period from the sample index (what firmware computes).
fn generate() -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(config::MAGIC);
    out.extend_from_slice(&(Which::ALL.len() as u32).to_le_bytes());
    for which in Which::ALL {
        let tr = simulate(which);
        let c = |name: &str| tr.signal(name).unwrap_or_else(|e| panic!("{e}"));
        let (tt, y, v, y_d, v_d, a_d) = (c("t"), c("y"), c("v"), c("y_d"), c("v_d"), c("a_d"));
        out.extend_from_slice(&(tr.len() as u32).to_le_bytes());
        for k in 0..tr.len() {
            // The trace's t is k Ts; the firmware's is (k mod period) Ts in f32.
            assert!((tt[k] - k as f64 * 1e-4).abs() < 1e-12, "t of sample {k}");
            let t = config::wrapped_time(k as u32, which.period());
            for x in [t, y[k] as f32, v[k] as f32, y_d[k] as f32]
                .into_iter()
                .chain([v_d[k] as f32, a_d[k] as f32])
            {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    out
}

fn committed() -> Vec<u8> {
    std::fs::read(trajectory_path()).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (ARRC_REGEN=1 cargo test --test firmware writes it)",
            trajectory_path().display()
        )
    })
}

/// The inputs of `which` in `file`.
fn inputs(file: &[u8], which: Which) -> Vec<arrc_core::MotorInput<f32>> {
    let body =
        config::section(file, which).unwrap_or_else(|| panic!("no {} section", which.name()));
    body.chunks_exact(RECORD_BYTES)
        .map(|r| config::decode(r).unwrap_or_else(|| panic!("short record")))
        .collect()
}

/// The f32 controllers of the firmware stepped on the host through `which`'s inputs.
fn host_outputs(file: &[u8], which: Which) -> Vec<f32> {
    let inputs = inputs(file, which);
    match which {
        Which::Arc => {
            let mut c = config::arc(which.period()).unwrap_or_else(|e| panic!("arc: {e}"));
            inputs.iter().map(|i| c.step(i).u).collect()
        }
        Which::Arrc => {
            let mem = [0.0_f32; config::ARRC_REGULATION_SLOTS];
            let mut c = config::arrc(mem).unwrap_or_else(|e| panic!("arrc: {e}"));
            inputs.iter().map(|i| c.step(i).u).collect()
        }
        Which::Dtrc => {
            let mem = [0.0_f32; config::REGULATION_PERIOD];
            let mut c = config::dtrc(mem).unwrap_or_else(|e| panic!("dtrc: {e}"));
            inputs.iter().map(|i| c.step(i).u).collect()
        }
    }
}

#[test]
fn trajectory_file_is_current() {
    let fresh = generate();
    assert_eq!(
        fresh.len(),
        12 + Which::ALL.len() * (4 + SAMPLES * RECORD_BYTES)
    );
    if std::env::var_os("ARRC_REGEN").is_some_and(|v| v == "1") {
        std::fs::write(trajectory_path(), &fresh)
            .unwrap_or_else(|e| panic!("{}: {e}", trajectory_path().display()));
        println!(
            "wrote {} ({} bytes)",
            trajectory_path().display(),
            fresh.len()
        );
    }
    assert!(
        committed() == fresh,
        "{} differs from the simulator's closed loops; rerun with ARRC_REGEN=1",
        trajectory_path().display()
    );
}

/// The open-loop f32 replay is the simulator's f64 controller to within f32 rounding: the
/// inputs were rounded to f32 (the 1 µm encoder steps of `y` are not exact in f32), the states
/// (θ̂, φ̂_d memory, DTRC history) accumulate f32 rounding, and ARC's Fourier terms see the
/// wrapped f32 `t`. The bound, 1e-3 of the largest |u| of the run, is a loose envelope of that.
#[test]
fn f32_replay_follows_the_f64_simulator() {
    let file = committed();
    for which in Which::ALL {
        let sim = simulate(which);
        let sim_u = sim.signal("u").unwrap_or_else(|e| panic!("{e}"));
        let host = host_outputs(&file, which);
        let scale = sim_u.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
        let worst = host
            .iter()
            .zip(sim_u)
            .map(|(&a, &b)| (f64::from(a) - b).abs())
            .fold(0.0, f64::max);
        println!(
            "{}: max |u_f32 - u_f64| = {worst:.3e} V, max |u| = {scale:.3e} V",
            which.name()
        );
        assert!(scale > 0.0, "{}: u is identically zero", which.name());
        assert!(
            worst <= 1e-3 * scale,
            "{}: f32 replay off the f64 simulator by {worst:e} (max |u| {scale:e})",
            which.name()
        );
    }
}

/// f32 time handling: over one hour at 10 kHz, `t` wrapped to the period from the integer
/// sample counter (what the firmware does, `config::wrapped_time`) keeps the phase of ARC's
/// Fourier terms `cos ωt` (evaluated as the f32 basis does, `sin_cos_f32`) to f32 rounding,
/// while an absolute f32 `t = k·Ts` drifts by more than 100 times as much (its spacing at 1 h
/// is 0.24 ms).
#[test]
fn wrapped_time_keeps_phase_for_an_hour() {
    let n = config::TRACKING_PERIOD;
    let w = config::omega(n);
    let hour = 3_600 * config::SAMPLE_RATE_HZ;
    let (mut wrapped, mut absolute) = (0.0_f64, 0.0_f64);
    for k in (0..hour).step_by(7) {
        let exact = (std::f64::consts::TAU * f64::from(k % n as u32) / n as f64).cos();
        let t_w = config::wrapped_time(k, n);
        let t_a = k as f32 * config::TS;
        // The firmware's own evaluation: the f32 kernel of the Fourier basis.
        let cos = |x: f32| f64::from(arrc_core::basis::sin_cos_f32(x).1);
        wrapped = wrapped.max((cos(w * t_w) - exact).abs());
        absolute = absolute.max((cos(w * t_a) - exact).abs());
    }
    println!(
        "max |cos wt - exact| over 1 h: wrapped t {wrapped:.2e}, absolute f32 t {absolute:.2e}"
    );
    assert!(wrapped < 2e-6, "wrapped t lost phase: {wrapped:e}");
    assert!(absolute > 100.0 * wrapped, "absolute t: {absolute:e}");
}

/// Writes a line straight to stderr, past libtest's output capture, so that it shows in a
/// plain `cargo test` run (a skip must be visible).
fn visible(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// Why the QEMU test cannot run here, if it cannot.
fn missing_tools() -> Option<String> {
    let qemu = Command::new("qemu-system-arm")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    if !qemu.is_ok_and(|s| s.success()) {
        return Some("qemu-system-arm not found (apt-get install qemu-system-arm)".into());
    }
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let sysroot = Command::new(rustc)
        .args(["--print", "sysroot"])
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let has_target = sysroot.is_some_and(|s| {
        Path::new(&s)
            .join("lib/rustlib/thumbv7em-none-eabihf/lib")
            .is_dir()
    });
    if !has_target {
        return Some(
            "target thumbv7em-none-eabihf not installed (rustup target add thumbv7em-none-eabihf)"
                .into(),
        );
    }
    None
}

/// Builds the firmware's `replay` image and returns the ELF's path.
fn build_firmware() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target_dir = root().join("target/firmware");
    let status = Command::new(cargo)
        .args(["build", "--release", "--bin", "replay", "--manifest-path"])
        .arg(root().join("examples/firmware/Cargo.toml"))
        .args(["--target", "thumbv7em-none-eabihf", "--target-dir"])
        .arg(&target_dir)
        .status()
        .unwrap_or_else(|e| panic!("cargo: {e}"));
    assert!(status.success(), "building examples/firmware failed");
    target_dir.join("thumbv7em-none-eabihf/release/replay")
}

/// Runs `elf` in QEMU (mps2-an386, semihosting) with a bounded time; returns its stdout.
fn run_qemu(elf: &Path) -> String {
    let mut child = Command::new("qemu-system-arm")
        .args(["-machine", "mps2-an386", "-cpu", "cortex-m4"])
        .args(["-display", "none", "-monitor", "none", "-serial", "none"])
        .args(["-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(elf)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("qemu-system-arm: {e}"));
    let mut stdout = child.stdout.take().unwrap_or_else(|| panic!("no stdout"));
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap_or_else(|e| panic!("wait: {e}")) {
            break s;
        }
        if start.elapsed() > QEMU_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("QEMU did not exit within {QEMU_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = reader.join().unwrap_or_default();
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    assert!(
        status.success(),
        "QEMU exited with {status} (semihosting exit code of the image)\nstdout tail: {}\nstderr: {err}",
        out.lines().rev().take(5).collect::<Vec<_>>().join(" | ")
    );
    out
}

/// The `u` bit patterns the firmware printed for `name`, and its `end` line's hash.
fn parse(out: &str, name: &str) -> (Vec<u32>, Option<u32>) {
    let mut bits = Vec::new();
    let mut hash = None;
    for line in out.lines() {
        let mut w = line.split_whitespace();
        match (w.next(), w.next()) {
            (Some("u"), Some(n)) if n == name => {
                let first: usize = w.next().and_then(|s| s.parse().ok()).unwrap_or(usize::MAX);
                assert_eq!(first, bits.len(), "{name}: line out of order: {line}");
                bits.extend(
                    w.map(|h| u32::from_str_radix(h, 16).unwrap_or_else(|e| panic!("{h}: {e}"))),
                );
            }
            (Some("end"), Some(n)) if n == name => {
                hash = line
                    .split_whitespace()
                    .find_map(|f| f.strip_prefix("fnv1a="))
                    .and_then(|h| u32::from_str_radix(h, 16).ok());
            }
            _ => {}
        }
    }
    (bits, hash)
}

#[test]
fn firmware_in_qemu_equals_host() {
    if let Some(why) = missing_tools() {
        // .ci/run installs both; on CI a missing tool is a failed install, not a skip.
        assert!(
            std::env::var_os("CI").is_none(),
            "CI=true but the firmware test cannot run: {why}"
        );
        visible(&format!("SKIPPED: firmware_in_qemu_equals_host: {why}"));
        return;
    }
    let elf = build_firmware();
    let out = run_qemu(&elf);
    // CP10/CP11 full access (the FPU is on: without it the first f32 instruction faults), and
    // FPSCR with flush-to-zero (bit 24) and default-NaN (bit 25) off.
    let fpu = out.lines().find(|l| l.starts_with("fpu ")).unwrap_or("");
    let fpscr = fpu
        .split_whitespace()
        .find_map(|f| f.strip_prefix("fpscr=0x"))
        .and_then(|h| u32::from_str_radix(h, 16).ok());
    assert!(
        fpu.starts_with("fpu cpacr=0x00f00000 enabled=true ")
            && fpscr.is_some_and(|f| f & (0b11 << 24) == 0),
        "FPU not enabled or not IEEE mode: {fpu}"
    );
    assert!(
        out.lines().any(|l| l == "done ok=true"),
        "replay incomplete"
    );
    let file = committed();
    let mut compared = 0;
    for which in Which::ALL {
        let host: Vec<u32> = host_outputs(&file, which)
            .iter()
            .map(|u| u.to_bits())
            .collect();
        let (target, hash) = parse(&out, which.name());
        assert_eq!(target.len(), host.len(), "{}: samples", which.name());
        // Bit equality: IEEE-754 single precision, the same code (arrc-core, nalgebra, the
        // pure-Rust libm on both sides), no fused multiply-add on either side, and the M4F FPU
        // with denormals on (FPSCR.FZ = 0 after reset), as x86-64 SSE.
        if let Some(k) = (0..host.len()).find(|&k| host[k] != target[k]) {
            panic!(
                "{}: sample {k} differs: target {} ({:08x}), host {} ({:08x})",
                which.name(),
                f32::from_bits(target[k]),
                target[k],
                f32::from_bits(host[k]),
                host[k]
            );
        }
        let host_hash = host.iter().fold(config::FNV_OFFSET, |h, &b| {
            config::fnv1a(h, f32::from_bits(b))
        });
        assert_eq!(hash, Some(host_hash), "{}: FNV-1a of u", which.name());
        println!(
            "{}: {} samples bit-equal (FNV-1a {host_hash:08x})",
            which.name(),
            host.len()
        );
        compared += host.len();
    }
    visible(&format!(
        "firmware_in_qemu_equals_host: {compared} samples compared (QEMU mps2-an386 vs host), \
         all bit-equal"
    ));
}
