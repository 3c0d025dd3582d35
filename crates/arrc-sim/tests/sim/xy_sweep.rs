//! Overrides and sweeps on X-Y scenarios: the `x.`/`y.` keys and the X-Y scenario's own fields
//! (`--set`, a sweep's `[set]` and `[grid]`), errors naming the whole key, the X-Y sweep's
//! columns, rows equal to their runs alone, and faults of an axis through the CLI.

use crate::cli;

use arrc_sim::sweep::{run_point, write_csv, Point, RowScalars, Sweep, SweepOptions, SweepSpec};
use arrc_sim::{
    apply_xy_override, run_xy, Contour, ControllerKind, RunOptions, XyControllers, XyRecording,
    XyScenario,
};

fn circle() -> XyScenario {
    XyScenario::preset("circle").unwrap()
}

/// The X and Y controllers of `c`.
fn kinds(c: XyControllers) -> [ControllerKind; 2] {
    [c.x, c.y]
}

fn set(s: &mut XyScenario, c: XyControllers, key: &str, value: toml::Value) -> String {
    match apply_xy_override(s, kinds(c), key, value) {
        Ok(()) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn x_y_overrides_edit_an_axis_s_tables_and_the_scenario_s_fields() {
    let arrc_q = XyControllers::both(ControllerKind::ArrcQ);
    let mut s = circle();
    for (key, value) in [
        ("x.plant.mass", toml::Value::Float(0.08)),
        ("y__sensors__resolution", 0.0.into()),
        ("x.k", 30.0.into()),
        ("y.controller.arc.k", 7.0.into()),
        ("contour.radius", 0.02.into()),
        ("cross_coupling.kp", 1000.0.into()),
        ("geometry.squareness_rad", 1e-4.into()),
        ("duration_s", 2.0.into()),
        ("seed", 3.into()),
    ] {
        assert_eq!(set(&mut s, arrc_q, key, value), "", "{key}");
    }
    assert_eq!(s.x.plant.mass, 0.08);
    assert_eq!(
        s.y.plant.mass,
        circle().y.plant.mass,
        "Y's plant is untouched"
    );
    assert_eq!(s.y.sensors.resolution, 0.0);
    assert_eq!(s.x.sensors.resolution, circle().x.sensors.resolution);
    let k = |s: &XyScenario, kind: ControllerKind, name: &str| {
        let st = s
            .axis(arrc_sim::AxisName::X)
            .controller
            .settings(kind, arrc_sim::System::Motor)
            .unwrap();
        st.to_json().unwrap()[name].clone()
    };
    assert_eq!(k(&s, ControllerKind::ArrcQ, "k"), 30.0);
    assert!(s
        .y
        .controller
        .iter()
        .any(|c| c.kind() == ControllerKind::Arc));
    assert!(matches!(s.contour, Contour::Circle { radius, .. } if radius == 0.02));
    assert_eq!(s.cross_coupling.kp, 1000.0);
    assert_eq!(s.geometry.squareness_rad, 1e-4);
    assert_eq!((s.duration_s, s.seed), (2.0, 3));
    // A fault table on one axis.
    let glitch: toml::Value = toml::from_str::<toml::Table>(
        "v = [{kind = \"encoder-glitch\", t_s = 0.3, duration_s = 1e-4, offset_m = 1e-5}]",
    )
    .unwrap()["v"]
        .clone();
    assert_eq!(set(&mut s, arrc_q, "y.faults", glitch), "");
    assert_eq!((s.x.faults.len(), s.y.faults.len()), (0, 1));
}

#[test]
fn a_bad_x_y_key_or_value_is_refused_naming_the_whole_key() {
    let pid = XyControllers::both(ControllerKind::Pid);
    for (key, value, needles) in [
        (
            "x.plant.mas",
            toml::Value::Float(1.0),
            &["x.plant.mas", "unknown field"][..],
        ),
        ("x.plant.mass", (-1.0).into(), &["x.plant.mass"][..]),
        (
            "y.sensors.resolution",
            (-1.0).into(),
            &["y.sensors.resolution"][..],
        ),
        (
            "x.seed",
            1.into(),
            &["x.seed", "not a table of an axis", "kp"][..],
        ),
        ("x.kk", 1.0.into(), &["x.kk", "pid", "kd"][..]),
        ("x.kp", "fast".into(), &["x.controller.pid.kp"][..]),
        (
            "z.plant.mass",
            1.0.into(),
            &["z.plant.mass", "X-Y scenario keys"][..],
        ),
        (
            "kp",
            1.0.into(),
            &["kp", "X-Y scenario keys", "x.<key>"][..],
        ),
        ("contour.radius", (-0.01).into(), &["contour", "radius"][..]),
        (
            "x..mass",
            1.0.into(),
            &["x..mass", "not an X-Y scenario key"][..],
        ),
        ("x", 1.0.into(), &["`x`"][..]),
        (
            "cross_coupling.kp",
            f64::NAN.into(),
            &["cross_coupling.kp"][..],
        ),
        (
            "y.faults",
            toml::from_str::<toml::Table>(
                "v = [{kind = \"encoder-glitch\", t_s = -1.0, duration_s = 1e-4, offset_m = 0.0}]",
            )
            .unwrap()["v"]
                .clone(),
            &["y.faults[0].t_s"][..],
        ),
    ] {
        let mut s = circle();
        let e = set(&mut s, pid, key, value);
        assert_eq!(e.lines().count(), 1, "{key}: {e}");
        for n in needles {
            assert!(e.contains(n), "{key}: `{n}` not in {e}");
        }
        assert_eq!(s, circle(), "{key}: the scenario changed on error");
    }
}

#[test]
fn an_override_runs_as_the_scenario_edited_by_hand() {
    let c = XyControllers::cross_coupled_pd();
    let options = RunOptions {
        seed: None,
        duration_s: Some(0.5),
    };
    let mut by_key = circle();
    apply_xy_override(&mut by_key, kinds(c), "x.plant.mass", 0.08.into()).unwrap();
    apply_xy_override(&mut by_key, kinds(c), "cross_coupling.kd", 10.0.into()).unwrap();
    let mut by_hand = circle();
    by_hand.x.plant.mass = 0.08;
    by_hand.cross_coupling.kd = 10.0;
    assert_eq!(by_key, by_hand);
    let a = run_xy(&by_key, c, &options, XyRecording::default()).unwrap();
    let b = run_xy(&circle(), c, &options, XyRecording::default()).unwrap();
    assert_eq!(
        a.contour,
        run_xy(&by_hand, c, &options, XyRecording::default())
            .unwrap()
            .contour
    );
    assert_ne!(a.contour, b.contour, "the override changed nothing");
}

fn run_cli(args: &[&str]) -> (bool, String, String) {
    let o = cli().args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    )
}

#[test]
fn cli_run_takes_x_y_overrides_and_names_a_bad_one() {
    let base = ["run", "--scenario", "circle", "--controller", "pid"];
    let (ok, plain, err) = run_cli(&[&base[..], &["--duration", "1.5"]].concat());
    assert!(ok, "{err}");
    let (ok, heavier, err) = run_cli(
        &[
            &base[..],
            &[
                "--duration",
                "1.5",
                "--set",
                "x.plant.mass=0.09",
                "--set",
                "y.kp=1000.0",
            ],
        ]
        .concat(),
    );
    assert!(ok, "{err}");
    assert_ne!(plain, heavier, "the overrides changed nothing");
    // With the overrides, the table is the one of the scenario edited the same way.
    let mut s = circle();
    let pid = XyControllers::both(ControllerKind::Pid);
    apply_xy_override(&mut s, kinds(pid), "x.plant.mass", 0.09.into()).unwrap();
    apply_xy_override(&mut s, kinds(pid), "y.kp", 1000.0.into()).unwrap();
    let r = run_xy(
        &s,
        pid,
        &RunOptions {
            seed: None,
            duration_s: Some(1.5),
        },
        XyRecording::default(),
    )
    .unwrap();
    let first = &r.contour.per_revolution[0];
    let shown = format!("{:.3}", first.max_contour_error * 1e6);
    assert!(
        heavier
            .lines()
            .any(|l| l.trim_start().starts_with('0') && l.contains(&shown)),
        "{shown} not in\n{heavier}"
    );
    for (set, needle) in [
        ("x.plant.mas=1", "x.plant.mas"),
        ("y.plant.mass=-1", "y.plant.mass"),
        ("q=1", "X-Y scenario keys"),
    ] {
        let (ok, out, err) = run_cli(&[&base[..], &["--set", set]].concat());
        assert!(!ok && out.is_empty(), "{set}: {out}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{set}: {err}");
    }
}

#[test]
fn cli_runs_the_faults_of_an_axis_and_names_the_axis_of_a_bad_one() {
    let dir = crate::temp_dir("xy-faults");
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenarios/circle-cw.toml"
    );
    let (ok, out, err) = run_cli(&[
        "run",
        "--scenario",
        example,
        "--controller",
        "pid",
        "--duration",
        "3.5",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("circle-cw"), "{out}");
    let bad = std::fs::read_to_string(example)
        .unwrap()
        .replace("t_s = 3.0", "t_s = -3.0");
    let path = dir.join("bad.toml");
    std::fs::write(&path, bad).unwrap();
    let (ok, _, err) = run_cli(&[
        "run",
        "--scenario",
        path.to_str().unwrap(),
        "--controller",
        "pid",
    ]);
    assert!(!ok);
    assert!(err.contains("y.faults[0].t_s"), "{err}");
    // A fault added by --set names its axis too.
    let (ok, _, err) = run_cli(&[
        "run",
        "--scenario",
        "circle",
        "--controller",
        "pid",
        "--set",
        "x.faults=[{kind = \"encoder-dropout\", t_s = 0.1, duration_s = -1.0}]",
    ]);
    assert!(!ok);
    assert!(err.contains("x.faults[0].duration_s"), "{err}");
}

/// Two X masses × two seeds of the circle, 1.2 s each, with the cross-coupled PD.
const XY_GRID: &str = r#"
scenario = "circle"
controller = "pid-cc"
duration_s = 1.2
seeds = [0, 4]
[set]
"y.sensors.position_noise_std" = 2e-7
[grid]
"x.plant.mass" = [0.06, 0.09]
"cross_coupling.kp" = [4000.0, 8000.0]
"#;

fn sweep(text: &str) -> arrc_sim::Result<Sweep> {
    Sweep::from_spec(&SweepSpec::from_toml_str(text, None)?, None)
}

#[test]
fn an_x_y_sweep_has_the_contour_and_axis_columns_and_each_row_is_its_run_alone() {
    let s = sweep(XY_GRID).unwrap();
    assert!(s.is_xy());
    assert_eq!(s.len(), 8);
    let header = s.header();
    let expected_start = [
        "run",
        "x.plant.mass",
        "cross_coupling.kp",
        "seed",
        "revolutions",
        "first_max_contour_error",
        "final_max_contour_error",
        "final_rms_contour_error",
        "first_reversal_spike",
        "final_reversal_spike",
        "final_circular_deviation",
        "x.transient",
    ];
    assert_eq!(&header[..expected_start.len()], &expected_start[..]);
    assert_eq!(header.last().map(String::as_str), Some("y.rejected"));
    let run = |jobs| {
        s.run(&SweepOptions {
            jobs: Some(jobs),
            ..SweepOptions::default()
        })
        .unwrap()
    };
    let rows = run(2);
    let csv = |rows: &[arrc_sim::sweep::SweepRow]| {
        let mut out = Vec::new();
        write_csv(&mut out, &s, rows).unwrap();
        String::from_utf8(out).unwrap()
    };
    let text = csv(&rows);
    assert_eq!(text, csv(&run(1)), "the table depends on jobs");
    assert_eq!(text.lines().count(), 9);
    for line in text.lines() {
        assert_eq!(line.split(',').count(), header.len(), "{line}");
    }
    let c = XyControllers::cross_coupled_pd();
    for (i, r) in rows.iter().enumerate() {
        let (overrides, seed) = s.point(i).unwrap();
        let mut alone = circle();
        apply_xy_override(
            &mut alone,
            kinds(c),
            "y.sensors.position_noise_std",
            2e-7.into(),
        )
        .unwrap();
        for (k, v) in &overrides {
            apply_xy_override(&mut alone, kinds(c), k, v.clone()).unwrap();
        }
        let a = run_xy(
            &alone,
            c,
            &RunOptions {
                seed: Some(seed),
                duration_s: Some(1.2),
            },
            XyRecording::default(),
        )
        .unwrap();
        let RowScalars::Xy { contour, x, y } = r.row.scalars else {
            panic!("run {i}: not an X-Y row");
        };
        let rev0 = &a.contour.per_revolution[0];
        assert_eq!(contour.revolutions, 1, "run {i}");
        assert_eq!(
            contour.first_max_contour_error.to_bits(),
            rev0.max_contour_error.to_bits()
        );
        assert_eq!(
            contour.first_reversal_spike.to_bits(),
            rev0.circle.unwrap().largest_spike().to_bits()
        );
        assert_eq!(contour.final_max_contour_error, rev0.max_contour_error);
        assert_eq!(x.final_error.to_bits(), a.x.metrics.final_error.to_bits());
        assert_eq!(y.chattering.to_bits(), a.y.metrics.chattering.to_bits());
        assert_eq!(y.saturated, a.y.counts.saturated);
        // The self-contained task (the X-Y scenario inline), also after its TOML round trip.
        let task = s.task(i).unwrap();
        assert_eq!(run_point(&task, None).unwrap(), r.row, "run {i}");
        let back = Point::from_toml_str(&task.to_toml_string().unwrap()).unwrap();
        assert_eq!(back, task);
        assert_eq!(run_point(&back, None).unwrap(), r.row, "run {i}");
    }
    // The seeds matter (noise on Y): runs 0 and 1 differ.
    assert_ne!(rows[0].row, rows[1].row);
}

fn refused(text: &str) -> String {
    match sweep(text) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted:\n{text}"),
    }
}

#[test]
fn a_bad_x_y_sweep_is_refused_before_any_run_naming_the_field() {
    let head = "scenario = \"circle\"\ncontroller = \"arc\"\nduration_s = 0.5\n";
    for (tail, needles) in [
        (
            "[grid]\n\"x.plant.mas\" = [1.0, 2.0]\n",
            &["grid.x.plant.mas"][..],
        ),
        (
            "[grid]\n\"x.plant.mass\" = [0.06, -1.0]\n",
            &["grid.x.plant.mass[1]"][..],
        ),
        (
            "[grid]\n\"y.k\" = [10.0, 10.0]\n",
            &["grid.y.k[1]", "repeated"][..],
        ),
        ("[grid]\nseed = [1, 2]\n", &["grid.seed", "seeds"][..]),
        (
            "[set]\n\"x.plant.mass\" = 0.07\n[grid]\nx__plant__mass = [0.06]\n",
            &["grid.x__plant__mass", "set.x.plant.mass"][..],
        ),
        ("[set]\nk = 1.0\n", &["set.k", "X-Y scenario keys"][..]),
        (
            "profile = \"paper\"\n",
            &["profile", "ideal profile only"][..],
        ),
    ] {
        let e = refused(&format!("{head}{tail}"));
        for n in needles {
            assert!(e.contains(n), "{tail}: `{n}` not in {e}");
        }
    }
    // `pid-cc` and X/Y need an X-Y scenario; a name that is no controller is refused at parse.
    let e = refused("scenario = \"tracking\"\ncontroller = \"pid-cc\"\n");
    assert!(
        e.contains("controller") && e.contains("X-Y scenarios only"),
        "{e}"
    );
    let e = refused("scenario = \"circle\"\ncontroller = \"lqr\"\n");
    assert!(e.contains("controller") && e.contains("pid-cc"), "{e}");
    // A per-axis pair runs.
    let s = sweep("scenario = \"circle\"\ncontroller = \"arc/pid\"\nduration_s = 0.2\n").unwrap();
    assert_eq!(s.controller().to_string(), "arc/pid");
    assert_eq!(s.run(&SweepOptions::default()).unwrap().len(), 1);
}

#[test]
fn cli_x_y_sweep_writes_the_table_and_each_runs_x_y_log() {
    let dir = crate::temp_dir("cli-xy-sweep");
    // An X-Y scenario file next to the spec.
    std::fs::write(dir.join("circle.toml"), circle().to_toml_string().unwrap()).unwrap();
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        "scenario = \"circle.toml\"\ncontroller = \"arrc-q\"\nduration_s = 0.3\n\
         [grid]\n\"x.k\" = [20.0, 40.0]\n",
    )
    .unwrap();
    let out = dir.join("table.csv");
    let o = cli()
        .arg("sweep")
        .arg(&spec)
        .args(["--jobs", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 3, "{table}");
    assert!(
        lines[0].starts_with("run,x.k,seed,revolutions,first_max_contour_error,"),
        "{table}"
    );
    assert!(lines[1].starts_with("0,20.0,0,0,") && lines[2].starts_with("1,40.0,0,0,"));
    // --logs: each run's X-Y log, the same bytes as `arrc-sim run --out` of that run alone.
    let logs = dir.join("logs");
    let o = cli()
        .arg("sweep")
        .arg(&spec)
        .arg("--out")
        .arg(&out)
        .arg("--logs")
        .arg(&logs)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), table);
    for (run, k) in [(0, "20.0"), (1, "40.0")] {
        let log = logs.join(arrc_sim::sweep::log_file_name(run, 2));
        let alone = dir.join(format!("alone-{run}.mcap"));
        let o = cli()
            .arg("run")
            .arg("--scenario")
            .arg(dir.join("circle.toml"))
            .args(["--controller", "arrc-q", "--duration", "0.3", "--seed", "0"])
            .args(["--set", &format!("x.k={k}"), "--out"])
            .arg(&alone)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&log).unwrap();
        assert!(
            bytes == std::fs::read(&alone).unwrap(),
            "run {run}: {log:?}"
        );
        let meta =
            arrc_mcap::read_metadata_bytes(&bytes, &arrc_mcap::ReadLimits::default()).unwrap();
        assert_eq!(meta["arrc"]["stage"], "xy");
    }
}
