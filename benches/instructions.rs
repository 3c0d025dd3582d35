//! Instructions per step of every controller (and per simulated sample of the closed loop),
//! counted by valgrind's callgrind: stable numbers that show a change independently of the noise
//! of a shared machine. See `benches/README.md`.
//!
//! * `cargo bench --bench instructions` (valgrind on the PATH): for each case, re-runs this binary
//!   under `valgrind --tool=callgrind --toggle-collect=*callgrind_region*` so that only the
//!   measured loop is counted, and prints `Ir / steps`. Extra non-flag arguments filter the cases
//!   by substring (`cargo bench --bench instructions -- arc`).
//! * `instructions CASE STEPS` runs one case (what valgrind is given); `instructions --list`
//!   lists the cases.
//! * Without `--bench` (`cargo test --benches`) or without valgrind, every case runs a few
//!   steps natively as a smoke test and nothing is counted.
//!
//! The count per step includes the loop and the input indexing around `step` (about 5
//! instructions); the controllers' construction and the inputs' generation are outside the
//! toggled region.

use std::hint::black_box;
use std::process::{Command, ExitCode};

use arrc::core::projection::project_step;
use arrc::core::{MotorInput, Real};
use arrc::sim::{
    run, run_with, ControllerKind, Hooks, Integrator, LogOptions, LogSink, Recording, RunOptions,
    Scenario,
};

mod common;
use common::{arc_fourier, arc_motor, arrc, dtrc, motor_inputs, proj_case, INPUTS, TS};

const SEED: u64 = 0x5EED_A22C;

/// Steps counted per controller case (10⁵: warm caches, every memory wrapped at least once for
/// L ≤ 10⁴ and a tenth of the way for L = 10⁵).
const STEPS: usize = 100_000;

/// Simulated samples counted per closed-loop case (one simulated second).
const SIM_SAMPLES: usize = 10_000;

/// The only function callgrind counts (`--toggle-collect=*callgrind_region*`).
#[inline(never)]
fn callgrind_region<F: FnMut(usize)>(steps: usize, mut f: F) {
    for k in 0..steps {
        f(k);
    }
}

fn motor_case<T: Real, O>(steps: usize, mut step: impl FnMut(&MotorInput<T>) -> O) {
    let inputs = motor_inputs::<T>(SEED);
    callgrind_region(steps, |k| {
        black_box(step(black_box(&inputs[k & (INPUTS - 1)])));
    });
}

fn proj_case_run<T: Real, const N: usize>(steps: usize) {
    let mut p = proj_case::<T, N>(SEED);
    let ts = arrc::core::c::<T>(TS);
    callgrind_region(steps, |k| {
        project_step(
            &mut p.theta,
            &p.gamma,
            black_box(&p.taus[k & (INPUTS - 1)]),
            ts,
            &p.min,
            &p.max,
        );
        black_box(&p.theta);
    });
}

/// The whole `run` (setup included, amortised over the samples) of `samples` samples.
fn sim_case(samples: usize, kind: ControllerKind) {
    let scenario = match Scenario::preset("tracking") {
        Ok(s) => s,
        Err(e) => panic!("tracking preset: {e}"),
    };
    let options = RunOptions {
        seed: None,
        duration_s: Some(samples as f64 / scenario.sample_rate_hz),
    };
    callgrind_region(1, |_| {
        match run(&scenario, kind, &options, Hooks::default()) {
            Ok(r) => {
                black_box(r);
            }
            Err(e) => panic!("run: {e}"),
        }
    });
}

/// `samples` samples of the `tracking` loop with `plant.integrator = integrator`, keeping no
/// trace (the CLI's `run` without `--out`), or streaming every sample to an MCAP log when
/// `logged` (the CLI's `run --out`; its zstd compression runs on a second thread, which the
/// region does not count: only the encoding and the hand-over on the loop's thread are).
fn integrator_case(samples: usize, kind: ControllerKind, integrator: Integrator, logged: bool) {
    let mut scenario = match Scenario::preset("tracking") {
        Ok(s) => s,
        Err(e) => panic!("tracking preset: {e}"),
    };
    scenario.plant.integrator = integrator;
    let options = RunOptions {
        seed: None,
        duration_s: Some(samples as f64 / scenario.sample_rate_hz),
    };
    let path = std::env::temp_dir().join(format!(
        "arrc-instructions-{}-{}.mcap",
        std::process::id(),
        integrator.name()
    ));
    callgrind_region(1, |_| {
        let mut sink = LogSink::new(&path, LogOptions::default());
        let mut recording = Recording::default();
        if logged {
            recording.sinks.push(&mut sink);
        }
        match run_with(&scenario, kind, &options, recording) {
            Ok(r) => {
                black_box(r);
            }
            Err(e) => panic!("run: {e}"),
        }
        if logged {
            if let Err(e) = sink.finish() {
                panic!("log: {e}");
            }
        }
    });
    let _ = std::fs::remove_file(&path);
}

/// Writing the MCAP log of a run of `samples` samples (`RunResult::write_mcap`, counted alone:
/// the run itself is outside the region).
fn log_case(samples: usize, kind: ControllerKind) {
    let scenario = match Scenario::preset("tracking") {
        Ok(s) => s,
        Err(e) => panic!("tracking preset: {e}"),
    };
    let options = RunOptions {
        seed: None,
        duration_s: Some(samples as f64 / scenario.sample_rate_hz),
    };
    let result = match run(&scenario, kind, &options, Hooks::default()) {
        Ok(r) => r,
        Err(e) => panic!("run: {e}"),
    };
    let path = std::env::temp_dir().join(format!("arrc-instructions-{}.mcap", std::process::id()));
    callgrind_region(1, |_| {
        if let Err(e) = result.write_mcap(&path, &arrc::sim::mcap_log::WriteOptions::default()) {
            panic!("write_mcap: {e}");
        }
    });
    let _ = std::fs::remove_file(&path);
}

/// Every case: (name, runner taking the number of steps, steps to count).
type Case = (&'static str, fn(usize), usize);

fn cases() -> Vec<Case> {
    vec![
        (
            "arc/f32/motor N=4",
            |n| {
                let mut a = arc_motor::<f32>();
                motor_case::<f32, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arc/f64/motor N=4",
            |n| {
                let mut a = arc_motor::<f64>();
                motor_case::<f64, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arc/f32/fourier N=21",
            |n| {
                let mut a = arc_fourier::<f32, 21>();
                motor_case::<f32, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arc/f64/fourier N=21",
            |n| {
                let mut a = arc_fourier::<f64, 21>();
                motor_case::<f64, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arc/f32/fourier N=41",
            |n| {
                let mut a = arc_fourier::<f32, 41>();
                motor_case::<f32, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arc/f64/fourier N=41",
            |n| {
                let mut a = arc_fourier::<f64, 41>();
                motor_case::<f64, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arrc/f32/L=2500",
            |n| {
                let mut a = arrc::<f32>(2_500);
                motor_case::<f32, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arrc/f64/L=2500",
            |n| {
                let mut a = arrc::<f64>(2_500);
                motor_case::<f64, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arrc/f32/L=10000",
            |n| {
                let mut a = arrc::<f32>(10_000);
                motor_case::<f32, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arrc/f64/L=10000",
            |n| {
                let mut a = arrc::<f64>(10_000);
                motor_case::<f64, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arrc/f32/L=100000",
            |n| {
                let mut a = arrc::<f32>(100_000);
                motor_case::<f32, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "arrc/f64/L=100000",
            |n| {
                let mut a = arrc::<f64>(100_000);
                motor_case::<f64, _>(n, |x| a.step(x));
            },
            STEPS,
        ),
        (
            "dtrc/f32/N=100",
            |n| {
                let mut d = dtrc::<f32>(100);
                motor_case::<f32, _>(n, |x| d.step(x));
            },
            STEPS,
        ),
        (
            "dtrc/f64/N=100",
            |n| {
                let mut d = dtrc::<f64>(100);
                motor_case::<f64, _>(n, |x| d.step(x));
            },
            STEPS,
        ),
        (
            "dtrc/f32/N=1000",
            |n| {
                let mut d = dtrc::<f32>(1_000);
                motor_case::<f32, _>(n, |x| d.step(x));
            },
            STEPS,
        ),
        (
            "dtrc/f64/N=1000",
            |n| {
                let mut d = dtrc::<f64>(1_000);
                motor_case::<f64, _>(n, |x| d.step(x));
            },
            STEPS,
        ),
        ("projection/f32/N=4", proj_case_run::<f32, 4>, STEPS),
        ("projection/f64/N=4", proj_case_run::<f64, 4>, STEPS),
        ("projection/f32/N=41", proj_case_run::<f32, 41>, STEPS),
        ("projection/f64/N=41", proj_case_run::<f64, 41>, STEPS),
        (
            "closed_loop/tracking/arc",
            |n| sim_case(n, ControllerKind::Arc),
            SIM_SAMPLES,
        ),
        (
            "closed_loop/tracking/arrc",
            |n| sim_case(n, ControllerKind::Arrc),
            SIM_SAMPLES,
        ),
        (
            "closed_loop/tracking/dtrc",
            |n| sim_case(n, ControllerKind::Dtrc),
            SIM_SAMPLES,
        ),
        (
            "mcap_log/tracking/arc",
            |n| log_case(n, ControllerKind::Arc),
            SIM_SAMPLES,
        ),
        (
            "closed_loop/tracking/pid",
            |n| sim_case(n, ControllerKind::Pid),
            SIM_SAMPLES,
        ),
        (
            "integrator/arc/no-log/rk4x4",
            |n| integrator_case(n, ControllerKind::Arc, Integrator::Rk4x4, false),
            SIM_SAMPLES,
        ),
        (
            "integrator/arc/no-log/adaptive",
            |n| integrator_case(n, ControllerKind::Arc, Integrator::Adaptive, false),
            SIM_SAMPLES,
        ),
        (
            "integrator/pid/no-log/rk4x4",
            |n| integrator_case(n, ControllerKind::Pid, Integrator::Rk4x4, false),
            SIM_SAMPLES,
        ),
        (
            "integrator/pid/no-log/adaptive",
            |n| integrator_case(n, ControllerKind::Pid, Integrator::Adaptive, false),
            SIM_SAMPLES,
        ),
        (
            "integrator/arc/log/rk4x4",
            |n| integrator_case(n, ControllerKind::Arc, Integrator::Rk4x4, true),
            SIM_SAMPLES,
        ),
        (
            "integrator/arc/log/adaptive",
            |n| integrator_case(n, ControllerKind::Arc, Integrator::Adaptive, true),
            SIM_SAMPLES,
        ),
        (
            "integrator/pid/log/rk4x4",
            |n| integrator_case(n, ControllerKind::Pid, Integrator::Rk4x4, true),
            SIM_SAMPLES,
        ),
        (
            "integrator/pid/log/adaptive",
            |n| integrator_case(n, ControllerKind::Pid, Integrator::Adaptive, true),
            SIM_SAMPLES,
        ),
    ]
}

/// `Ir` total of a callgrind output file (its `summary:` or `totals:` line).
fn callgrind_total(path: &std::path::Path) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines()
        .find_map(|l| {
            l.strip_prefix("summary:")
                .or_else(|| l.strip_prefix("totals:"))
        })
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
}

fn count_all(filters: &[String]) -> ExitCode {
    let exe = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("cannot find this binary: {e}");
            return ExitCode::FAILURE;
        }
    };
    let dir = std::env::temp_dir().join(format!("arrc-callgrind-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("cannot create {}: {e}", dir.display());
        return ExitCode::FAILURE;
    }
    println!(
        "{:<32} {:>8} {:>14} {:>12}",
        "case", "steps", "Ir (region)", "Ir / step"
    );
    let mut failed = false;
    for (i, (name, _, steps)) in cases().into_iter().enumerate() {
        if !filters.is_empty() && !filters.iter().any(|f| name.contains(f.as_str())) {
            continue;
        }
        let out = dir.join(format!("case{i}.out"));
        let status = Command::new("valgrind")
            .arg("--tool=callgrind")
            .arg("--toggle-collect=*callgrind_region*")
            .arg(format!("--callgrind-out-file={}", out.display()))
            .arg(&exe)
            .arg(name)
            .arg(steps.to_string())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status();
        match (status, callgrind_total(&out)) {
            (Ok(s), Some(ir)) if s.success() => {
                let per = ir as f64 / steps as f64;
                println!("{name:<32} {steps:>8} {ir:>14} {per:>12.1}");
            }
            (s, _) => {
                eprintln!("{name}: valgrind failed ({s:?})");
                failed = true;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let bench_mode = args.iter().any(|a| a == "--bench");
    let plain: Vec<String> = args
        .iter()
        .filter(|a| !a.starts_with("--"))
        .cloned()
        .collect();
    if args.iter().any(|a| a == "--list") {
        for (name, _, steps) in cases() {
            println!("{name}: {steps} steps");
        }
        return ExitCode::SUCCESS;
    }
    // `instructions CASE STEPS`: one case (under valgrind, from `count_all`).
    if let [name, steps] = plain.as_slice() {
        if let (Some((_, f, _)), Ok(n)) = (
            cases().into_iter().find(|(c, _, _)| c == name),
            steps.parse::<usize>(),
        ) {
            f(n);
            return ExitCode::SUCCESS;
        }
    }
    if bench_mode && valgrind_available() {
        return count_all(&plain);
    }
    if bench_mode {
        eprintln!("valgrind not found: no instruction counts (smoke run only)");
    }
    for (name, f, _) in cases() {
        f(
            if name.starts_with("closed_loop") || name.starts_with("integrator") {
                100
            } else {
                1_000
            },
        );
    }
    println!("instructions: smoke run of every case passed (counts need `cargo bench`)");
    ExitCode::SUCCESS
}
