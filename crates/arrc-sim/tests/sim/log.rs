use arrc_sim::{partial_path, read_log, read_metadata, LogMetadata, LogSample, LogWriter, TOPICS};

use crate::temp_dir;

fn metadata() -> LogMetadata {
    LogMetadata {
        scenario_toml: arrc_sim::Scenario::preset("tracking")
            .unwrap()
            .to_toml_string()
            .unwrap(),
        controller: "arc".into(),
        controller_params: "gamma = 1000".into(),
        seed: 42,
        sample_rate_hz: 10_000.0,
    }
}

fn sample(k: u64, theta: &[f64]) -> LogSample<'_> {
    let x = k as f64;
    LogSample {
        y_d: x * 1e-3,
        v_d: x * 2e-3,
        a_d: -x,
        y: x * 1e-6,
        v: 0.1 + x,
        x1: x * 1.1e-6,
        x2: x / 3.0,
        e1: -x * 1e-7,
        xi: x * 0.7,
        u: 1.0 / (x + 1.0),
        u_a: 0.25,
        u_s1: -0.5,
        u_s2: x.sin(),
        u_applied: (1.0 / (x + 1.0)).min(10.0),
        theta_hat: theta,
        d: x.cos(),
    }
}

fn write(path: &std::path::Path, n: u64) {
    let mut w = LogWriter::create(path, &metadata()).unwrap();
    let mut theta = [0.0f64; 4];
    for k in 0..n {
        theta[0] = k as f64;
        theta[3] = -(k as f64) / 7.0;
        w.write(k, &sample(k, &theta)).unwrap();
    }
    assert_eq!(w.finish().unwrap(), path);
}

#[test]
fn round_trip_every_topic() {
    let dir = temp_dir("round_trip");
    let path = dir.join("run.mcap");
    let n = 1234;
    write(&path, n);
    assert!(path.exists());
    assert!(!partial_path(&path).exists());
    let log = read_log(&path).unwrap();
    assert_eq!(log.topics.len(), TOPICS.len());
    for topic in TOPICS {
        let s = &log.topics[topic];
        assert_eq!(s.len(), n as usize, "{topic}");
        for (k, &t) in s.log_time_ns.iter().enumerate() {
            assert_eq!(t, k as u64 * 100_000, "{topic}");
        }
    }
    for k in [0usize, 1, 500, 1233] {
        let e = sample(k as u64, &[]);
        let f = |topic, field| log.field(topic, field).unwrap()[k];
        assert_eq!(f("/reference", "y_d"), e.y_d);
        assert_eq!(f("/reference", "v_d"), e.v_d);
        assert_eq!(f("/reference", "a_d"), e.a_d);
        assert_eq!(f("/measurement", "y"), e.y);
        assert_eq!(f("/measurement", "v"), e.v);
        assert_eq!(f("/state", "x1"), e.x1);
        assert_eq!(f("/state", "x2"), e.x2);
        assert_eq!(f("/error", "e1"), e.e1);
        assert_eq!(f("/error", "xi"), e.xi);
        assert_eq!(f("/control", "u"), e.u);
        assert_eq!(f("/control", "u_a"), e.u_a);
        assert_eq!(f("/control", "u_s1"), e.u_s1);
        assert_eq!(f("/control", "u_s2"), e.u_s2);
        assert_eq!(f("/control", "u_applied"), e.u_applied);
        assert_eq!(f("/disturbance", "d"), e.d);
        let theta = &log.array("/estimate", "theta_hat").unwrap()[k];
        assert_eq!(theta, &vec![k as f64, 0.0, 0.0, -(k as f64) / 7.0]);
    }
    let times = log.topics["/state"].times_s();
    assert!((times[10_usize.min(n as usize - 1)] - 1e-3).abs() < 1e-15);

    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
    for channel in summary.channels.values() {
        assert_eq!(channel.message_encoding, "json");
        let schema = channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let _: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
    }

    let meta = read_metadata(&path).unwrap();
    assert_eq!(meta["controller"], "arc");
    assert_eq!(meta["controller_params"], "gamma = 1000");
    assert_eq!(meta["seed"], "42");
    assert_eq!(meta["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(meta["sample_rate_hz"], "10000");
    let scenario = arrc_sim::Scenario::from_toml_str(&meta["scenario"]).unwrap();
    assert_eq!(scenario, arrc_sim::Scenario::preset("tracking").unwrap());
    assert_eq!(log.metadata["arrc"], meta);
}

#[test]
fn equal_runs_give_equal_bytes() {
    let dir = temp_dir("determinism");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    write(&a, 3000);
    write(&b, 3000);
    let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(!ba.is_empty());
    assert_eq!(ba, bb);
}

#[test]
fn non_finite_values_read_back_as_nan() {
    let dir = temp_dir("nan");
    let path = dir.join("nan.mcap");
    let mut w = LogWriter::create(&path, &metadata()).unwrap();
    let theta = [f64::NAN, 1.0];
    let mut s = sample(0, &theta);
    s.u = f64::INFINITY;
    s.d = f64::NAN;
    w.write(0, &s).unwrap();
    w.finish().unwrap();
    let log = read_log(&path).unwrap();
    assert!(log.field("/control", "u").unwrap()[0].is_nan());
    assert!(log.field("/disturbance", "d").unwrap()[0].is_nan());
    let theta = &log.array("/estimate", "theta_hat").unwrap()[0];
    assert!(theta[0].is_nan() && theta[1] == 1.0);
}

#[test]
fn unwritable_path_fails_at_create() {
    let err = LogWriter::create("/no/such/dir/run.mcap", &metadata()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("/no/such/dir/run.mcap.partial"), "{msg}");
    let dir = temp_dir("is_dir");
    let msg = LogWriter::create(&dir, &metadata())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("directory"), "{msg}");
    let bad = LogMetadata {
        sample_rate_hz: 0.0,
        ..metadata()
    };
    let msg = LogWriter::create(dir.join("x.mcap"), &bad)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("sample_rate_hz"), "{msg}");
}

#[test]
fn unfinished_writer_leaves_no_file_at_path() {
    let dir = temp_dir("unfinished");
    let path = dir.join("run.mcap");
    {
        let mut w = LogWriter::create(&path, &metadata()).unwrap();
        for k in 0..100 {
            w.write(k, &sample(k, &[1.0])).unwrap();
        }
        assert!(w.partial_path().exists());
        assert!(!path.exists());
        // dropped without finish()
    }
    assert!(!path.exists());
    assert!(!partial_path(&path).exists());
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none());
}

#[test]
fn finish_replaces_an_old_log() {
    let dir = temp_dir("replace");
    let path = dir.join("run.mcap");
    std::fs::write(&path, b"old").unwrap();
    write(&path, 10);
    assert_eq!(read_log(&path).unwrap().topics["/state"].len(), 10);
}

#[test]
fn an_interrupted_rerun_leaves_no_old_log_looking_current() {
    let dir = temp_dir("rerun");
    let path = dir.join("run.mcap");
    write(&path, 10);
    assert!(path.exists());
    {
        let mut w = LogWriter::create(&path, &metadata()).unwrap();
        w.write(0, &sample(0, &[1.0])).unwrap();
        // interrupted: dropped without finish()
    }
    assert!(
        !path.exists(),
        "the previous run's complete log is still at PATH"
    );
}

#[test]
fn reading_garbage_is_an_error() {
    let dir = temp_dir("garbage");
    let path = dir.join("bad.mcap");
    std::fs::write(&path, b"not an mcap file").unwrap();
    let msg = read_log(&path).unwrap_err().to_string();
    assert!(msg.contains("bad.mcap"), "{msg}");
    assert!(read_log(dir.join("missing.mcap")).is_err());
}

#[test]
#[ignore = "throughput measurement: cargo test --release -p arrc-sim --test sim -- --ignored log_throughput --nocapture"]
fn log_throughput() {
    let dir = temp_dir("log_throughput");
    let path = dir.join("big.mcap");
    let start = std::time::Instant::now();
    write(&path, 50_000);
    let el = start.elapsed().as_secs_f64();
    let size = std::fs::metadata(&path).unwrap().len();
    let start = std::time::Instant::now();
    let log = read_log(&path).unwrap();
    let rd = start.elapsed().as_secs_f64();
    assert_eq!(log.topics["/control"].len(), 50_000);
    println!(
        "write {:.0} ns/sample, {size} bytes for 50 000 samples; read {:.0} ns/sample",
        el / 5e4 * 1e9,
        rd / 5e4 * 1e9
    );
}
