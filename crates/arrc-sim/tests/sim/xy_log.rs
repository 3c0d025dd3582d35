//! The MCAP log of an X-Y run: both axes under their names, the contour, the metadata of an
//! X-Y run; streamed and written from the traces alike, byte for byte, and as safely as a
//! single-axis log.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::cli;

use arrc_sim::mcap_log::{read_log, read_metadata, LogData, ReadLimits, WriteOptions};
use arrc_sim::{
    run_xy, ControllerKind, LogOptions, RunOptions, XyControllers, XyLogSink, XyRecording,
    XyRunResult, XyScenario, XySink, CONTOUR_SIGNALS, CONTOUR_TOPIC, FAULT_SIGNALS, LOOP_SIGNALS,
};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/scenarios")
        .join(name)
}

/// `scenario` with `controllers` for `duration_s`, keeping every sample and streaming the log
/// to `path` (`every`-th sample).
fn logged(
    scenario: &XyScenario,
    controllers: XyControllers,
    duration_s: f64,
    path: &Path,
    every: u64,
) -> XyRunResult {
    let mut sink = XyLogSink::new(
        path,
        LogOptions {
            every,
            write: WriteOptions::default(),
        },
    );
    let r = run_xy(
        scenario,
        controllers,
        &RunOptions {
            seed: None,
            duration_s: Some(duration_s),
        },
        XyRecording {
            trace_every: Some(1),
            sinks: vec![&mut sink as &mut dyn XySink],
            progress: None,
        },
    )
    .unwrap();
    sink.finish().unwrap();
    r
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Every field of `log` equals the run's traces, bit for bit, at every `every`-th sample.
fn assert_log_is_the_run(log: &LogData, r: &XyRunResult, every: usize) {
    let n = r.samples as usize;
    let rows = n.div_ceil(every);
    for (axis, a) in [("x", &r.x), ("y", &r.y)] {
        let topic = format!("/{axis}/loop");
        let data = &log.topics[&topic];
        assert_eq!(data.log_time_ns.len(), rows, "{topic}");
        let expected_ns: Vec<u64> = (0..n as u64).step_by(every).map(|k| k * 100_000).collect();
        assert_eq!(data.log_time_ns, expected_ns, "{topic}");
        let names: Vec<&str> = LOOP_SIGNALS[1..]
            .iter()
            .chain(a.signals)
            .map(|s| s.name)
            .collect();
        for name in &names {
            let logged = &data.fields[*name];
            let kept: Vec<f64> = a
                .trace
                .signal(name)
                .unwrap()
                .iter()
                .step_by(every)
                .copied()
                .collect();
            assert_eq!(bits(&logged.values), bits(&kept), "{topic}.{name}");
        }
        let est = a.estimate.map_or(0, |_| 1);
        assert_eq!(data.fields.len(), names.len() + est, "{topic}");
        if let Some((e, rows_all)) = a.trace.estimate() {
            let logged = &data.fields[e.name];
            assert_eq!(logged.width, e.len);
            let kept: Vec<f64> = rows_all
                .chunks(e.len)
                .step_by(every)
                .flatten()
                .copied()
                .collect();
            assert_eq!(bits(&logged.values), bits(&kept), "{topic}.{}", e.name);
        }
    }
    let contour = &log.topics[CONTOUR_TOPIC];
    assert_eq!(contour.fields.len(), CONTOUR_SIGNALS.len() - 1);
    for s in &CONTOUR_SIGNALS[1..] {
        let kept: Vec<f64> = r
            .contour_column(s.name)
            .unwrap()
            .iter()
            .step_by(every)
            .copied()
            .collect();
        assert_eq!(
            bits(&contour.fields[s.name].values),
            bits(&kept),
            "/contour.{}",
            s.name
        );
    }
}

#[test]
fn an_x_y_log_holds_both_axes_and_the_contour_as_run() {
    let dir = crate::temp_dir("xy-log");
    let circle = XyScenario::preset("circle").unwrap();
    let path = dir.join("circle.mcap");
    let r = logged(
        &circle,
        XyControllers::both(ControllerKind::ArrcQ),
        0.3,
        &path,
        1,
    );
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    assert_eq!(
        log.topics.keys().collect::<Vec<_>>(),
        ["/contour", "/x/loop", "/y/loop"]
    );
    assert_log_is_the_run(&log, &r, 1);
    // The path in one message: the tool on the 10 mm circle.
    let (x, y) = (
        &log.topics[CONTOUR_TOPIC].fields["x_tool"].values,
        &log.topics[CONTOUR_TOPIC].fields["y_tool"].values,
    );
    assert!(x
        .iter()
        .zip(y)
        .all(|(x, y)| (x.hypot(*y) - 0.01).abs() < 1e-4));
    let meta = &log.metadata["arrc"];
    let get = |k: &str| meta.get(k).map(String::as_str);
    assert_eq!(get("stage"), Some("xy"));
    assert_eq!(get("controller"), Some("arrc-q"));
    assert_eq!(get("controller_x"), Some("arrc-q"));
    assert_eq!(get("controller_y"), Some("arrc-q"));
    assert_eq!(get("cross_coupled"), Some("false"));
    assert_eq!(get("seed"), Some("0"));
    assert_eq!(get("sample_rate_hz"), Some("10000"));
    assert!(get("controller_params_x").unwrap().starts_with('{'));
    // The scenario recorded is the X-Y scenario as run: it loads back and runs the same.
    let back = XyScenario::from_toml_str(get("scenario").unwrap()).unwrap();
    assert_eq!(back.duration_s, 0.3);
    assert!(!meta.contains_key("controller_params"));
    // The same log from the kept traces, byte for byte.
    let from_traces = dir.join("from-traces.mcap");
    r.write_mcap(&from_traces, &WriteOptions::default())
        .unwrap();
    assert!(std::fs::read(&path).unwrap() == std::fs::read(&from_traces).unwrap());
}

#[test]
fn x_y_logs_are_deterministic_and_name_each_axis_controller() {
    let dir = crate::temp_dir("xy-log-determinism");
    let figure8 = XyScenario::preset("figure8").unwrap();
    let both = XyControllers::parse("arc/pid").unwrap();
    let a = logged(&figure8, both, 0.2, &dir.join("a.mcap"), 1);
    logged(&figure8, both, 0.2, &dir.join("b.mcap"), 1);
    assert!(
        std::fs::read(dir.join("a.mcap")).unwrap() == std::fs::read(dir.join("b.mcap")).unwrap()
    );
    let meta = read_metadata(&dir.join("a.mcap"), &ReadLimits::default()).unwrap();
    let meta = &meta["arrc"];
    assert_eq!(meta["controller"], "arc/pid");
    assert_eq!(meta["controller_x"], "arc");
    assert_eq!(meta["controller_y"], "pid");
    let log = read_log(&dir.join("a.mcap"), &ReadLimits::default()).unwrap();
    assert!(log.field("/x/loop", "theta_hat").is_some());
    assert!(log.field("/y/loop", "u_p").is_some() && log.field("/y/loop", "theta_hat").is_none());
    assert_log_is_the_run(&log, &a, 1);
    // Another seed changes the bytes (the seed is in the metadata).
    let mut other = figure8.clone();
    other.seed = 7;
    logged(&other, both, 0.2, &dir.join("c.mcap"), 1);
    assert!(
        std::fs::read(dir.join("a.mcap")).unwrap() != std::fs::read(dir.join("c.mcap")).unwrap()
    );
}

#[test]
fn the_cross_coupled_pd_and_a_thinned_log() {
    let dir = crate::temp_dir("xy-log-cc");
    let circle = XyScenario::preset("circle").unwrap();
    let path = dir.join("cc.mcap");
    let r = logged(&circle, XyControllers::cross_coupled_pd(), 0.25, &path, 10);
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    assert_log_is_the_run(&log, &r, 10);
    assert_eq!(log.topics[CONTOUR_TOPIC].log_time_ns.len(), 250);
    assert!(log.topics[CONTOUR_TOPIC].fields["eps_hat"]
        .values
        .iter()
        .any(|&e| e != 0.0));
    let meta = &log.metadata["arrc"];
    assert_eq!(meta["controller"], "pid-cc");
    assert_eq!(meta["cross_coupled"], "true");
}

#[test]
fn a_fault_on_one_axis_is_logged_on_that_axis_only() {
    let dir = crate::temp_dir("xy-log-faults");
    let s = XyScenario::from_file(example("circle-cw.toml")).unwrap();
    let path = dir.join("faults.mcap");
    let r = logged(&s, XyControllers::both(ControllerKind::Arc), 3.5, &path, 1);
    assert_eq!(r.y.faults.encoder_glitch, 1);
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    assert!(!log.topics.contains_key("/x/fault"));
    let fault = &log.topics["/y/fault"];
    assert_eq!(fault.fields.len(), FAULT_SIGNALS.len());
    // Sample 0, then each of 2 changes as a pair (old state, new state).
    assert_eq!(fault.len(), 1 + 2 * 2);
    assert_eq!(
        fault.fields["encoder_glitch"].values,
        [0.0, 0.0, 1.0, 1.0, 0.0]
    );
    assert_eq!(
        fault.log_time_ns,
        [
            0,
            2_999_900_000,
            3_000_000_000,
            3_000_000_000,
            3_000_100_000
        ]
    );
    assert_log_is_the_run(&log, &r, 1);
    let from_traces = dir.join("from-traces.mcap");
    r.write_mcap(&from_traces, &WriteOptions::default())
        .unwrap();
    assert!(std::fs::read(&path).unwrap() == std::fs::read(&from_traces).unwrap());
}

#[test]
fn a_run_without_a_trace_has_no_log_to_write() {
    let circle = XyScenario::preset("circle").unwrap();
    let r = run_xy(
        &circle,
        XyControllers::both(ControllerKind::Pid),
        &RunOptions {
            seed: None,
            duration_s: Some(0.01),
        },
        XyRecording::default(),
    )
    .unwrap();
    let path = crate::temp_dir("xy-log-no-trace").join("none.mcap");
    let e = r.write_mcap(&path, &WriteOptions::default()).unwrap_err();
    assert!(e.to_string().contains("trace"), "{e}");
    assert!(!path.exists());
}

#[test]
fn arrc_sim_run_logs_an_x_y_scenario_with_equal_bytes_for_equal_seeds() {
    let dir = crate::temp_dir("xy-log-cli");
    let mut bytes = Vec::new();
    for name in ["a.mcap", "b.mcap"] {
        let out = cli()
            .current_dir(&dir)
            .args(["run", "--scenario", "circle", "--controller", "arrc-q"])
            .args(["--duration", "0.5", "--seed", "3", "--out", name])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        crate::assert_success(&out);
        assert!(text.contains(&format!("log: {name}")), "{text}");
        bytes.push(std::fs::read(dir.join(name)).unwrap());
    }
    assert!(bytes[0] == bytes[1], "equal seeds, different logs");
    // What the library writes for the same run, byte for byte (the CLI streams it).
    let mut circle = XyScenario::preset("circle").unwrap();
    circle.seed = 3;
    logged(
        &circle,
        XyControllers::both(ControllerKind::ArrcQ),
        0.5,
        &dir.join("lib.mcap"),
        1,
    );
    assert!(std::fs::read(dir.join("lib.mcap")).unwrap() == bytes[0]);
    let log = read_log(&dir.join("a.mcap"), &ReadLimits::default()).unwrap();
    assert_eq!(log.topics["/x/loop"].len(), 5000);
    assert_eq!(log.metadata["arrc"]["seed"], "3");
    // --log-every and --log-precision as for a single axis.
    let out = cli()
        .current_dir(&dir)
        .args(["run", "--scenario", "circle", "--controller", "pid"])
        .args(["--duration", "0.5", "--cross-coupled", "--out", "cc.mcap"])
        .args(["--log-every", "5", "--log-precision", "f32"])
        .output()
        .unwrap();
    crate::assert_success(&out);
    let log = read_log(&dir.join("cc.mcap"), &ReadLimits::default()).unwrap();
    assert_eq!(log.topics[CONTOUR_TOPIC].len(), 1000);
    assert_eq!(log.metadata["arrc"]["controller"], "pid-cc");
}

#[test]
fn an_x_y_log_never_replaces_its_scenario_or_a_directory_and_fails_before_the_run() {
    let dir = crate::temp_dir("xy-log-cli-safe");
    let scenario = dir.join("mine.toml");
    std::fs::copy(example("circle-cw.toml"), &scenario).unwrap();
    let before = std::fs::read(&scenario).unwrap();
    std::fs::create_dir(dir.join("sub.mcap")).unwrap();
    for target in [
        scenario.clone(),
        dir.join("sub.mcap"),
        dir.join("no/such/dir/x.mcap"),
    ] {
        let out = cli()
            .args(["run", "--scenario"])
            .arg(&scenario)
            .args(["--controller", "arc", "--duration", "0.1", "--out"])
            .arg(&target)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{target:?}");
        // Nothing ran: no table was printed, and the error is one line.
        assert!(
            out.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stdout)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    assert_eq!(std::fs::read(&scenario).unwrap(), before);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(left.iter().all(|n| !n.ends_with(".tmp")), "{left:?}");
}

#[test]
fn an_interrupted_x_y_run_leaves_nothing() {
    crate::hostile::interrupted_run_leaves_nothing(
        "INT",
        &["--scenario", "circle", "--controller", "arrc-q"],
    );
}

/// Disk full on a 64 KiB tmpfs (needs root; skipped visibly otherwise): the run's metrics
/// come back, `finish` names the path, and no temporary is left.
#[test]
fn a_full_disk_fails_the_x_y_log_and_leaves_nothing() {
    let dir = crate::temp_dir("xy-log-full");
    if !crate::mount_small_tmpfs(&dir) {
        eprintln!("SKIPPED: cannot mount a tmpfs (not root?): disk-full case not tested");
        return;
    }
    let path = dir.join("full.mcap");
    let mut sink = XyLogSink::new(&path, LogOptions::default());
    let r = run_xy(
        &XyScenario::preset("circle").unwrap(),
        XyControllers::both(ControllerKind::Pid),
        &RunOptions {
            seed: None,
            duration_s: Some(1.0),
        },
        XyRecording {
            sinks: vec![&mut sink as &mut dyn XySink],
            ..XyRecording::default()
        },
    );
    let finished = sink.finish();
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let _ = Command::new("umount").arg(&dir).status();
    assert_eq!(r.unwrap().contour.per_revolution.len(), 1);
    let msg = finished.unwrap_err().to_string();
    assert!(
        msg.contains("no space left on device") && msg.contains("full.mcap"),
        "{msg}"
    );
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// Every plot path of docs/foxglove-xy-layout.json (the series and the path panel's x-axis,
/// `/topic.field`) names a scalar field of an X-Y log.
#[test]
fn the_foxglove_x_y_layout_names_logged_fields() {
    let layout = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/foxglove-xy-layout.json"),
    )
    .unwrap();
    let layout: serde_json::Value = serde_json::from_str(&layout).unwrap();
    let path = crate::temp_dir("xy-foxglove").join("cc.mcap");
    let circle = XyScenario::preset("circle").unwrap();
    logged(&circle, XyControllers::cross_coupled_pd(), 0.01, &path, 1);
    let log = read_log(&path, &ReadLimits::default()).unwrap();
    let mut paths = 0;
    for panel in layout["configById"].as_object().unwrap().values() {
        let x_axis = panel.get("xAxisPath").map(|p| &p["value"]);
        let series = panel["paths"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| &p["value"]);
        for p in series.chain(x_axis) {
            let p = p.as_str().unwrap();
            let (topic, field) = p.rsplit_once('.').unwrap();
            assert!(
                log.field(topic, field).is_some_and(|c| c.width == 1),
                "{p} is not in an X-Y log"
            );
            paths += 1;
        }
    }
    assert!(paths >= 8, "{paths}");
}
