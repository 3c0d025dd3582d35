//! Measures `arrc_sim::mcap_log` on a realistic stream: the tracking preset, ARC, 10 s at
//! 10 kHz, written as `/plant` (10 scalars) and `/control` (5 scalars + θ̂[4]) for every
//! compression and precision; prints bytes per sample, write and read times (medians).
//!
//! `cargo run --release -p arrc-sim --example mcap_log_measure [-- OUT_DIR]`
//! (OUT_DIR keeps the logs, e.g. for the official Python reader).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use arrc_sim::mcap_log::{
    read_log, Compression, FieldShape, FieldSpec, LogWriter, Precision, ReadLimits, TopicSpec,
    WriteOptions,
};
use arrc_sim::{ControllerKind, Hooks, RunOptions, Scenario, Trace};

const PLANT: [&str; 10] = [
    "y_d",
    "v_d",
    "a_d",
    "y",
    "v",
    "x1",
    "x2",
    "e1",
    "d",
    "u_applied",
];
thread_local! {
    static LEVEL: std::cell::RefCell<Vec<i32>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Repetitions per measurement.
const REPS: usize = 10;
const CONTROL: [&str; 5] = ["u", "u_a", "u_s1", "u_s2", "xi"];

fn one_topic() -> bool {
    std::env::var_os("ONE_TOPIC").is_some()
}

fn spec(n_theta: usize) -> Vec<TopicSpec> {
    if one_topic() {
        let mut all = spec_two(n_theta);
        let control = all.pop().unwrap();
        let mut plant = all.pop().unwrap();
        plant.topic = "/sample".into();
        plant.message = "arrc.Sample".into();
        plant.fields.extend(control.fields);
        return vec![plant];
    }
    spec_two(n_theta)
}

fn spec_two(n_theta: usize) -> Vec<TopicSpec> {
    let f = |name: &str, shape| FieldSpec {
        name: name.into(),
        unit: String::new(),
        description: String::new(),
        shape,
    };
    let mut control: Vec<FieldSpec> = CONTROL.iter().map(|n| f(n, FieldShape::Scalar)).collect();
    control.push(f("theta_hat", FieldShape::Vector(n_theta)));
    vec![
        TopicSpec {
            topic: "/plant".into(),
            message: "arrc.Plant".into(),
            fields: PLANT.iter().map(|n| f(n, FieldShape::Scalar)).collect(),
        },
        TopicSpec {
            topic: "/control".into(),
            message: "arrc.Control".into(),
            fields: control,
        },
    ]
}

fn write(trace: &Trace, path: &Path, options: &WriteOptions, fs: u64) -> f64 {
    let t0 = Instant::now();
    let mut w =
        LogWriter::create(path, &spec(trace.estimate_len), &BTreeMap::new(), options).unwrap();
    let n = trace.t.len();
    let w_theta = trace.estimate_len;
    let mut plant = [0.0; 10];
    let mut control = vec![0.0; 5 + w_theta];
    for k in 0..n {
        let time = (k as u64 * 1_000_000_000) / fs;
        plant = [
            trace.y_d[k],
            trace.v_d[k],
            trace.a_d[k],
            trace.y[k],
            trace.v[k],
            trace.x1[k],
            trace.x2[k],
            trace.e1[k],
            trace.d[k],
            trace.u_applied[k],
        ];
        if one_topic() {
            let mut all = plant.to_vec();
            all.extend_from_slice(&[
                trace.u[k],
                trace.u_a[k],
                trace.u_s1[k],
                trace.u_s2[k],
                trace.xi[k],
            ]);
            all.extend_from_slice(&trace.theta_hat[k * w_theta..(k + 1) * w_theta]);
            w.write(0, time, &all).unwrap();
            continue;
        }
        w.write(0, time, &plant).unwrap();
        control[..5].copy_from_slice(&[
            trace.u[k],
            trace.u_a[k],
            trace.u_s1[k],
            trace.u_s2[k],
            trace.xi[k],
        ]);
        control[5..].copy_from_slice(&trace.theta_hat[k * w_theta..(k + 1) * w_theta]);
        w.write(1, time, &control).unwrap();
    }
    let _ = plant;
    let t1 = Instant::now();
    w.finish().unwrap();
    if std::env::var_os("SHOW_FINISH").is_some() {
        eprintln!(
            "  finish (summary, sync, rename): {:.1} ms",
            t1.elapsed().as_secs_f64() * 1e3
        );
    }
    t0.elapsed().as_secs_f64()
}

/// CPU time of the whole process (all threads), s, from /proc/self/stat (10 ms ticks).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11).and_then(|x| x.parse().ok()).unwrap_or(0.0)
        + f.get(12).and_then(|x| x.parse().ok()).unwrap_or(0.0);
    ticks / 100.0
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    if let Some(path) = std::env::var_os("READ_ONLY") {
        for _ in 0..20 {
            let t0 = Instant::now();
            read_log(std::path::Path::new(&path), &ReadLimits::default()).unwrap();
            eprintln!("read {:.1} ms", t0.elapsed().as_secs_f64() * 1e3);
        }
        return;
    }
    let keep = std::env::args().nth(1).map(PathBuf::from);
    let dir = keep
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join("arrc-mcap-measure"));
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = Scenario::preset("tracking").unwrap();
    let options = RunOptions {
        duration_s: Some(10.0),
        ..Default::default()
    };
    let mut sim = Vec::new();
    let mut result = None;
    let c0 = cpu_s();
    for _ in 0..REPS {
        let t0 = Instant::now();
        let r = arrc_sim::run(&scenario, ControllerKind::Arc, &options, Hooks::default()).unwrap();
        sim.push(t0.elapsed().as_secs_f64());
        result = Some(r);
    }
    let sim_cpu = (cpu_s() - c0) / REPS as f64;
    let r = result.unwrap();
    let fs = r.scenario.sample_rate_hz as u64;
    let n = r.trace.t.len();
    let sim = median(sim);
    println!(
        "unlogged run: {:.1} ms wall (median), {:.1} ms CPU (mean) ({n} samples, {:.0}x real time)",
        sim * 1e3,
        sim_cpu * 1e3,
        10.0 / sim
    );
    println!("| compression | precision | chunk | thread | B/sample | write ms wall | write ms CPU | (run+write) / run, CPU | read ms wall | read ms CPU |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut cases = Vec::new();
    for background in [true, false] {
        for c in [Compression::Zstd, Compression::Lz4, Compression::None] {
            for p in [Precision::F64, Precision::F32] {
                cases.push((c, p, 1u64 << 20, background));
            }
        }
    }
    cases.push((Compression::Zstd, Precision::F64, 256 << 10, true));
    cases.push((Compression::Zstd, Precision::F64, 4 << 20, true));
    if let Some(levels) = std::env::var_os("LEVELS") {
        cases.clear();
        for l in levels.to_string_lossy().split(',') {
            let l: i32 = l.parse().unwrap();
            cases.push((Compression::Zstd, Precision::F64, 1 << 20, l > -100));
            LEVEL.with(|c| c.borrow_mut().push(l));
        }
    }
    for (case_no, (compression, precision, chunk_size, background)) in cases.into_iter().enumerate()
    {
        let zstd_level = LEVEL
            .with(|c| c.borrow().get(case_no).copied())
            .unwrap_or(arrc_sim::mcap_log::ZSTD_LEVEL);
        let path = dir.join(format!(
            "tracking-{compression}-{precision}-{}k.mcap",
            chunk_size >> 10
        ));
        let options = WriteOptions {
            compression,
            precision,
            chunk_size,
            background,
            zstd_level,
            ..WriteOptions::default()
        };
        let c0 = cpu_s();
        let wt = median(
            (0..REPS)
                .map(|_| write(&r.trace, &path, &options, fs))
                .collect(),
        );
        let wcpu = (cpu_s() - c0) / REPS as f64;
        let size = std::fs::metadata(&path).unwrap().len();
        let c0 = cpu_s();
        let rt = median(
            (0..REPS)
                .map(|_| {
                    let t0 = Instant::now();
                    let log = read_log(&path, &ReadLimits::default()).unwrap();
                    assert_eq!(log.topics.values().next().unwrap().len(), n);
                    t0.elapsed().as_secs_f64()
                })
                .collect(),
        );
        let rcpu = (cpu_s() - c0) / REPS as f64;
        println!(
            "| {compression}{} | {precision} | {} KiB | {} | {:.1} | {:.1} | {:.1} | {:.2} | {:.1} | {:.1} |",
            if compression == Compression::Zstd { format!(" {zstd_level}") } else { String::new() },
            chunk_size >> 10,
            if background { "yes" } else { "no" },
            size as f64 / n as f64,
            wt * 1e3,
            wcpu * 1e3,
            (sim_cpu + wcpu) / sim_cpu,
            rt * 1e3,
            rcpu * 1e3
        );
    }
    if one_topic() {
        return;
    }
    // Values read back equal the trace (f64, zstd).
    let path = dir.join("tracking-zstd-f64-1024k.mcap");
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    assert_eq!(log.field("/plant", "e1").unwrap().values, r.trace.e1);
    assert_eq!(
        log.field("/control", "theta_hat").unwrap().values,
        r.trace.theta_hat
    );
    println!("read-back of tracking-zstd-f64 equals the trace");
    if keep.is_some() {
        // Raw little-endian f64 of every trace signal, for the official-reader check.
        let mut raw = Vec::new();
        for name in PLANT.iter().chain(CONTROL.iter()) {
            let c = &log
                .field(
                    if PLANT.contains(name) {
                        "/plant"
                    } else {
                        "/control"
                    },
                    name,
                )
                .unwrap()
                .values;
            raw.extend(c.iter().flat_map(|x| x.to_le_bytes()));
        }
        raw.extend(
            log.field("/control", "theta_hat")
                .unwrap()
                .values
                .iter()
                .flat_map(|x| x.to_le_bytes()),
        );
        std::fs::write(dir.join("tracking-values.f64"), raw).unwrap();
    }
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
