//! Sweeps: the same table whatever `jobs` is, each row equal to its run alone, grid order, a
//! bad spec refused before any run, and the `arrc-sim sweep` command.

use crate::cli;

use arrc_sim::sweep::{
    log_file_name, run_point, write_csv, Point, ScenarioSource, Sweep, SweepOptions, SweepSpec,
};
use arrc_sim::{
    apply_override, diverges, run, ControllerKind, Hooks, Profile, RunOptions, Scenario, SimError,
};

/// 2 gains × 2 adaptation rates × 3 seeds of the `noise` preset, 0.1 s each.
const GRID: &str = r#"
scenario = "noise"
controller = "arc"
duration_s = 0.1
seeds = [0, 5, 9]
[set]
k_e = 30.0
[grid]
k = [10.0, 40.0]
gamma = [[500.0, 500.0, 500.0, 0.0], [2000.0, 2000.0, 2000.0, 0.0]]
"#;

fn sweep(text: &str) -> arrc_sim::Result<Sweep> {
    Sweep::from_spec(&SweepSpec::from_toml_str(text, None)?, None)
}

fn csv_of(s: &Sweep, jobs: usize) -> Vec<u8> {
    let rows = s
        .run(&SweepOptions {
            jobs: Some(jobs),
            ..SweepOptions::default()
        })
        .unwrap();
    let mut out = Vec::new();
    write_csv(&mut out, s, &rows).unwrap();
    out
}

#[test]
fn jobs_1_and_2_give_byte_identical_csv() {
    let s = sweep(GRID).unwrap();
    assert_eq!(s.len(), 12);
    let one = csv_of(&s, 1);
    let two = csv_of(&s, 2);
    assert_eq!(one, two);
    let text = String::from_utf8(one).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 13, "{text}");
    assert_eq!(
        lines[0],
        "run,k,gamma,seed,transient,final_error,convergence_time,chattering,converged,period_s,\
         held,saturated,rejected"
    );
    // The seeds matter on `noise`: rows 0 and 1 (seeds 0 and 5) differ in their metrics.
    let metrics = |l: &str| l.split(',').skip(8).collect::<Vec<_>>().join(",");
    assert_ne!(metrics(lines[1]), metrics(lines[2]), "{text}");
}

#[test]
fn every_row_equals_its_run_alone() {
    let s = sweep(GRID).unwrap();
    let rows = s
        .run(&SweepOptions {
            jobs: Some(2),
            ..SweepOptions::default()
        })
        .unwrap();
    assert_eq!(rows.len(), s.len());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.run, i);
        let (overrides, seed) = s.point(i).unwrap();
        assert_eq!(r.row.seed, seed);
        // The run alone, through the trace-keeping `run` and the CLI's override path.
        let mut scenario = Scenario::preset("noise").unwrap();
        apply_override(&mut scenario, ControllerKind::Arc, "k_e", 30.0.into()).unwrap();
        for (k, v) in &overrides {
            apply_override(&mut scenario, ControllerKind::Arc, k, v.clone()).unwrap();
        }
        let options = RunOptions {
            seed: Some(seed),
            duration_s: Some(0.1),
        };
        let alone = run(&scenario, ControllerKind::Arc, &options, Hooks::default()).unwrap();
        let m = &alone.metrics;
        let bits = |x: f64| x.to_bits();
        let row = r.row.scalars.axis().expect("a single-axis row");
        assert_eq!(bits(row.transient), bits(m.transient), "run {i}");
        assert_eq!(bits(row.final_error), bits(m.final_error), "run {i}");
        assert_eq!(
            bits(row.convergence_time),
            bits(m.convergence_time),
            "run {i}"
        );
        assert_eq!(bits(row.chattering), bits(m.chattering), "run {i}");
        assert_eq!(bits(row.period_s), bits(m.period_s), "run {i}");
        assert_eq!(row.converged, !diverges(&alone));
        assert_eq!(
            (row.held, row.saturated, row.rejected),
            (alone.held, alone.saturated, alone.rejected)
        );
        // And the one-point API that Python calls.
        let mut all = vec![("k_e".to_string(), toml::Value::Float(30.0))];
        all.extend(overrides);
        let point = Point {
            scenario: ScenarioSource::Preset("noise".into()),
            controller: ControllerKind::Arc.into(),
            profile: Profile::Ideal,
            overrides: all,
            seed: Some(seed),
            duration_s: Some(0.1),
        };
        assert_eq!(run_point(&point, None).unwrap(), r.row, "run {i}");
        // The self-contained task, also after its TOML round trip (another process's copy).
        let task = s.task(i).unwrap();
        assert_eq!(run_point(&task, None).unwrap(), r.row, "run {i}");
        let text = task.to_toml_string().unwrap();
        let back = Point::from_toml_str(&text).unwrap();
        assert_eq!(back, task, "{text}");
        assert_eq!(run_point(&back, None).unwrap(), r.row, "run {i}");
    }
    assert!(s.task(s.len()).is_none());
}

#[test]
fn a_point_s_toml_names_what_is_wrong() {
    for (text, needle) in [
        ("controller = \"arc\"\n", "scenario"),
        ("controller = \"arc\"\nscenario = 3\n", "scenario"),
        (
            "controller = \"arc\"\nscenario = \"tracking\"\nkk = 1\n",
            "kk",
        ),
        (
            "controller = \"arc\"\n[scenario]\nduration_s = -1.0\n",
            "missing field",
        ),
    ] {
        let e = Point::from_toml_str(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
}

#[test]
fn runs_go_in_grid_order_first_key_slowest_seeds_fastest() {
    let s = sweep(GRID).unwrap();
    let f = |x: f64| toml::Value::Float(x);
    let g = |x: f64| toml::Value::Array(vec![f(x), f(x), f(x), f(0.0)]);
    let expect = [
        (f(10.0), g(500.0), 0),
        (f(10.0), g(500.0), 5),
        (f(10.0), g(500.0), 9),
        (f(10.0), g(2000.0), 0),
    ];
    for (i, (k, gamma, seed)) in expect.into_iter().enumerate() {
        let (o, sd) = s.point(i).unwrap();
        assert_eq!(o, vec![("k".into(), k), ("gamma".into(), gamma)], "run {i}");
        assert_eq!(sd, seed);
    }
    let (o, _) = s.point(6).unwrap();
    assert_eq!(o[0].1, f(40.0));
    assert!(s.point(12).is_none());
    // The order is the file's, not alphabetical.
    let head = "scenario = \"tracking\"\ncontroller = \"arc\"\n[grid]\n";
    let keys = |body: &str| sweep(&format!("{head}{body}")).unwrap().keys().to_vec();
    assert_eq!(keys("k = [1.0]\nepsilon = [1.0]\n"), ["k", "epsilon"]);
    assert_eq!(keys("epsilon = [1.0]\nk = [1.0]\n"), ["epsilon", "k"]);
}

/// The spec error's field, or a panic with what came instead.
fn refused_field(text: &str) -> String {
    match sweep(text) {
        Err(SimError::SweepSpec { field, reason, .. }) => {
            assert!(!reason.is_empty());
            field
        }
        other => panic!("expected a spec error, got {other:?}"),
    }
}

#[test]
fn a_bad_grid_key_value_or_seed_is_refused_naming_the_field() {
    let base = "scenario = \"tracking\"\ncontroller = \"arc\"\nduration_s = 0.1\n";
    let cases = [
        ("[grid]\nkk = [1.0]\n", "grid.kk"),
        ("[grid]\n\"plant.mas\" = [1.0]\n", "grid.plant.mas"),
        ("[grid]\nk = [10.0, -1.0]\n", "grid.k[1]"),
        ("[grid]\nk = [10.0, \"x\"]\n", "grid.k[1]"),
        ("[grid]\nk = 10.0\n", "grid.k"),
        ("[grid]\nk = []\n", "grid.k"),
        ("[grid]\nseed = [1, 2]\n", "grid.seed"),
        ("[set]\nkk = 1.0\n", "set.kk"),
        // Each value is fine alone (θ̂(0) ≤ θmax with the defaults), not together.
        (
            "[grid]\ntheta_hat0 = [[0.0, 0.0, 0.0, 0.12]]\ntheta_max = [[2.0, 2.0, 2.0, 0.11]]\n",
            "grid",
        ),
        ("seeds = [1, -2]\n", "seeds[1]"),
        ("seeds = [3, 3]\n", "seeds[1]"),
        ("seeds = [0.5]\n", "seeds[0]"),
        ("seeds = 0\n", "seeds"),
        ("seeds = []\n", "seeds"),
        ("seeds = \"all\"\n", "seeds"),
        // A repeated grid value repeats its runs, like a repeated seed.
        ("[grid]\nk = [10.0, 20.0, 10.0]\n", "grid.k[2]"),
        // A field edited twice: by [set] and the grid, under two spellings, or the duration
        // that the spec's duration_s replaces.
        ("[set]\nk = 20.0\n[grid]\nk = [10.0]\n", "grid.k"),
        (
            "[grid]\nplant__mass = [0.02]\n\"plant.mass\" = [0.03]\n",
            "grid.plant.mass",
        ),
        ("[grid]\nduration_s = [0.1, 0.2]\n", "grid.duration_s"),
        ("[set]\nduration_s = 0.2\n", "set.duration_s"),
    ];
    for (extra, field) in cases {
        assert_eq!(refused_field(&format!("{base}{extra}")), field, "{extra}");
    }
    let tail = "controller = \"arc\"\n";
    assert_eq!(
        refused_field(&format!("scenario = \"nope\"\n{tail}")),
        "scenario"
    );
    assert_eq!(
        refused_field(&format!(
            "scenario = \"tracking\"\n{tail}duration_s = -1.0\n"
        )),
        "duration_s"
    );
    assert_eq!(
        refused_field(&format!("scenario = \"tracking\"\n{tail}gird = 1\n")),
        "gird"
    );
    // A key with a line break or a control character is named on one line (found by the
    // sweep_spec fuzz target; the input is its seed fuzz/seeds/sweep_spec/key-with-a-newline.toml).
    let e = sweep(&format!("{base}[grid]\n\"pl\\nt.mas{{\" = [0.02, 0.03]\n")).unwrap_err();
    let m = e.to_string();
    assert!(!m.contains('\n') && m.contains("`grid.pl t.mas{"), "{m:?}");
    // The same at the top level, an unknown key (fuzz/seeds/sweep_spec/top-key-with-a-newline.toml).
    let e = sweep(&format!("{base}\"pl\\nt.mas{{\" = [0.02, 0.03]\n")).unwrap_err();
    let m = e.to_string();
    assert!(!m.contains('\n') && m.contains("`pl t.mas{`"), "{m:?}");
    let e = sweep(&format!("{base}[set]\n\"k\\u001b[2J\" = 1.0\n")).unwrap_err();
    let m = e.to_string();
    assert!(
        !m.contains('\u{1b}') && m.contains("set.k\\u{1b}[2J"),
        "{m:?}"
    );
    // The message names the key and what is allowed.
    let e = sweep(&format!("{base}[grid]\nkk = [1.0]\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("`grid.kk`") && e.contains("gamma"), "{e}");
    // Without the spec's duration_s, the grid may sweep the duration.
    let s =
        sweep("scenario = \"tracking\"\ncontroller = \"arc\"\n[grid]\nduration_s = [0.1, 0.2]\n");
    assert_eq!(s.unwrap().len(), 2);
    // A bad value of a key after the first is named too, not only the first point's.
    assert_eq!(
        refused_field(&format!(
            "{base}[grid]\nk = [10.0, 20.0]\nepsilon = [0.1, -1.0]\n"
        )),
        "grid.epsilon[1]"
    );
}

#[test]
fn a_cancelled_sweep_stops_and_says_so() {
    let s = sweep(GRID).unwrap();
    let stop = |done: usize, _: usize| done < 2;
    let r = s.run(&SweepOptions {
        jobs: Some(1),
        progress: Some(&stop),
        ..SweepOptions::default()
    });
    match r {
        Err(SimError::SweepCancelled { done, total }) => {
            assert_eq!(total, 12);
            assert!((2..12).contains(&done), "{done}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn cli_sweep_writes_the_table_and_one_log_per_run_whatever_jobs() {
    let dir = crate::temp_dir("cli-sweep");
    // A scenario file next to the spec, named relative to the spec's folder.
    let scenario = Scenario::preset("noise").unwrap().to_toml_string().unwrap();
    std::fs::write(dir.join("base.toml"), scenario).unwrap();
    let spec = GRID.replace("scenario = \"noise\"", "scenario = \"base.toml\"");
    let spec = spec.replace("seeds = [0, 5, 9]", "seeds = 2");
    std::fs::write(dir.join("spec.toml"), spec).unwrap();
    let mut tables = Vec::new();
    for jobs in ["1", "2"] {
        let out = dir.join(format!("table-{jobs}.csv"));
        let logs = dir.join(format!("logs-{jobs}"));
        let o = cli()
            .arg("sweep")
            .arg(dir.join("spec.toml"))
            .args(["--jobs", jobs, "--out"])
            .arg(&out)
            .arg("--logs")
            .arg(&logs)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        tables.push(std::fs::read(&out).unwrap());
        let names: Vec<_> = (0..8).map(|i| log_file_name(i, 8)).collect();
        let mut found: Vec<_> = std::fs::read_dir(&logs)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        found.sort();
        assert_eq!(found, names);
        let log = arrc_sim::mcap_log::read_log(&logs.join(&names[7]), &Default::default()).unwrap();
        assert_eq!(log.topics["/loop"].fields["e1"].values.len(), 1000);
    }
    assert_eq!(tables[0], tables[1]);
    assert_eq!(String::from_utf8_lossy(&tables[0]).lines().count(), 9);
    // Standard output without --out: the same table.
    let o = cli()
        .arg("sweep")
        .arg(dir.join("spec.toml"))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(o.stdout, tables[0]);
}

#[test]
fn cli_sweep_refuses_a_bad_spec_before_any_run() {
    let dir = crate::temp_dir("cli-sweep-bad");
    let spec = GRID.replace("k = [10.0, 40.0]", "kk = [10.0, 40.0]");
    std::fs::write(dir.join("spec.toml"), spec).unwrap();
    let out = dir.join("table.csv");
    let logs = dir.join("logs");
    let o = cli()
        .arg("sweep")
        .arg(dir.join("spec.toml"))
        .arg("--out")
        .arg(&out)
        .arg("--logs")
        .arg(&logs)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("`grid.kk`"), "{err}");
    assert!(!out.exists() && !logs.exists(), "a run started");
}

#[test]
fn a_failing_run_stops_the_sweep_naming_the_run() {
    let s = sweep(GRID).unwrap();
    let dir = crate::temp_dir("sweep-fail");
    // Run 4's log target is a folder: that run cannot write its log.
    std::fs::create_dir_all(dir.join(log_file_name(4, s.len()))).unwrap();
    let r = s.run(&SweepOptions {
        jobs: Some(2),
        logs: Some(dir),
        ..SweepOptions::default()
    });
    match r {
        Err(SimError::SweepRun { run, point, .. }) => {
            assert_eq!(run, 4);
            assert!(
                point.contains("seed = 5") && point.contains("k = 10"),
                "{point}"
            );
        }
        other => panic!("{other:?}"),
    }
}
