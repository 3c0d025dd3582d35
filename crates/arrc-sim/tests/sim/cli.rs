//! The `arrc-sim` binary: listing, runs, logs and error exits.

use crate::cli;

#[test]
fn scenarios_lists_every_preset() {
    let out = cli().arg("scenarios").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for name in arrc_sim::Scenario::preset_names() {
        assert!(
            text.lines().any(|l| l.starts_with(name)),
            "{name} missing:\n{text}"
        );
    }
}

#[test]
fn run_prints_metrics_per_period_and_writes_a_log() {
    let path = crate::temp_dir("cli-run").join("out.mcap");
    let out = cli()
        .args(["run", "--scenario", "tracking", "--controller", "arc"])
        .args(["--seed", "3", "--duration", "2", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    crate::assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("seed 3") && text.contains("20000 samples"),
        "{text}"
    );
    assert!(
        text.contains("transient") && text.contains("final"),
        "{text}"
    );
    let periods = text
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<u32>().is_ok())
        })
        .count();
    assert_eq!(periods, 2, "{text}");
    let log = arrc_sim::mcap_log::read_log(&path, &Default::default()).unwrap();
    assert_eq!(log.topics["/loop"].fields["e1"].values.len(), 20_000);
}

#[test]
fn errors_are_one_line_with_a_non_zero_exit() {
    let cases: &[&[&str]] = &[
        &["run", "--scenario", "tracking", "--controller", "lqr"],
        &[
            "run",
            "--scenario",
            "no-such-scenario",
            "--controller",
            "arc",
        ],
        &[
            "run",
            "--scenario",
            "tracking",
            "--controller",
            "arc",
            "--set",
            "k=-1",
        ],
        &[
            "run",
            "--scenario",
            "tracking",
            "--controller",
            "arc",
            "--duration=-2",
        ],
    ];
    let expect = ["lqr", "no-such-scenario", "`k`", "duration_s"];
    for (args, word) in cases.iter().zip(expect) {
        let out = cli().args(*args).output().unwrap();
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(word), "{args:?}: {err}");
    }
}

#[test]
fn an_unwritable_log_path_fails_before_the_run() {
    let path = crate::temp_dir("cli-unwritable").join("no/such/dir/out.mcap");
    let out = cli()
        .args([
            "run",
            "--scenario",
            "tracking",
            "--controller",
            "arc",
            "--out",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    // Nothing ran: no metrics were printed.
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!path.exists());
}

#[test]
fn a_scenario_file_runs_and_a_bad_one_is_refused_by_field() {
    let dir = crate::temp_dir("cli-file");
    let good = dir.join("good.toml");
    let mut s = arrc_sim::Scenario::preset("tracking").unwrap();
    s.duration_s = 0.2;
    std::fs::write(&good, s.to_toml_string().unwrap()).unwrap();
    let out = cli()
        .args(["run", "--controller", "arrc", "--scenario"])
        .arg(&good)
        .output()
        .unwrap();
    crate::assert_success(&out);
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"x\"\nduration_s = 1.0\n[reference]\nkind = \"ramp\"\n",
    )
    .unwrap();
    let out = cli()
        .args(["run", "--controller", "arc", "--scenario"])
        .arg(&bad)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("ramp") && err.contains("cosine"), "{err}");
}

#[test]
fn a_bad_table_of_another_controller_is_refused_at_load() {
    let dir = crate::temp_dir("cli-bad-table");
    let path = dir.join("bad-arc.toml");
    let mut text = arrc_sim::Scenario::preset("tracking")
        .unwrap()
        .to_toml_string()
        .unwrap();
    text.push_str("\n[controller.arc]\nk = -1.0\n");
    std::fs::write(&path, text).unwrap();
    let out = cli()
        .args([
            "run",
            "--controller",
            "pid",
            "--duration",
            "0.01",
            "--scenario",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("controller.arc.k") && err.contains("-1"),
        "{err}"
    );
    // The same through --set, on a preset.
    let out = cli()
        .args(["run", "--scenario", "tracking", "--controller", "pid"])
        .args(["--set", "controller.arrc.decimation=0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("controller.arrc.decimation"), "{err}");
}

fn stderr_of(args: &[&str]) -> String {
    let out = cli().args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8(out.stderr).unwrap()
}

/// The error of `arrc-sim run --scenario <path> --controller arc` (which must fail), with
/// `text` written at `path` first.
fn run_file_error(path: &std::path::Path, text: &str) -> String {
    std::fs::write(path, text).unwrap();
    stderr_of(&[
        "run",
        "--scenario",
        path.to_str().unwrap(),
        "--controller",
        "arc",
    ])
}

#[test]
fn absurd_magnitudes_are_refused_with_the_field_and_its_range() {
    let base = [
        "run",
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--set",
    ];
    for (set, field, range) in [
        ("plant.mass=1e300", "plant.mass", "(0, 1000] V·s²/m"),
        (
            "plant.initial_velocity=1e300",
            "plant.initial_velocity",
            "[-100, 100] m/s",
        ),
        ("period_s=1e-12", "period_s", "[2e-4, 1e7] s"),
        (
            "sensors.resolution=1e9",
            "sensors.resolution",
            "[0, 0.01] m",
        ),
    ] {
        let mut args = base.to_vec();
        args.push(set);
        let err = stderr_of(&args);
        assert!(err.contains(field) && err.contains(range), "{set}: {err}");
        assert!(err.contains("1e300") || !set.contains("1e300"), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// A number or a boolean where a name is wanted (`plant.integrator`, `system`, an X-Y axis's
/// `x.plant.integrator`) is refused naming the key, what was given and that a name is wanted
/// (toml alone says "invalid type: unit variant, expected string only").
#[test]
fn a_non_string_where_a_name_is_wanted_says_what_was_given() {
    for (scenario, set, key, given) in [
        (
            "tracking",
            "plant.integrator=4",
            "`plant.integrator`",
            "integer 4",
        ),
        ("tracking", "system=4.5", "`system`", "float 4.5"),
        (
            "circle",
            "x.plant.integrator=true",
            "`x.plant.integrator`",
            "boolean true",
        ),
    ] {
        let err = stderr_of(&[
            "run",
            "--scenario",
            scenario,
            "--controller",
            "arc",
            "--set",
            set,
        ]);
        assert!(
            err.contains(key) && err.contains("expected a name") && err.contains(given),
            "{set}: {err}"
        );
        assert!(!err.contains("unit variant"), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// A period whose repetitive memory is past the limit (ARRC's slots, DTRC's delay line) is
/// refused naming the controller's key and the `period_s` that sized it.
#[test]
fn a_memory_past_the_limit_names_the_period_that_sized_it() {
    for (controller, key) in [
        ("arrc-q", "`controller.arrc-q.decimation`"),
        ("dtrc", "`controller.dtrc.n`"),
    ] {
        let err = stderr_of(&[
            "run",
            "--scenario",
            "tracking",
            "--controller",
            controller,
            "--set",
            "period_s=4000",
        ]);
        assert!(
            err.contains(key) && err.contains("period_s = 4000 s at 10000 Hz"),
            "{controller}: {err}"
        );
    }
}

#[test]
fn a_non_string_where_a_name_is_wanted_in_a_scenario_file_says_what_was_given() {
    let dir = crate::temp_dir("cli-name-in-file");
    for (text, given) in [
        ("name = \"x\"\n[plant]\nintegrator = 4\n", "got `4`"),
        ("name = \"x\"\nsystem = 4.5\n", "got `4.5`"),
        (
            "name = \"x\"\n[plant]\nintegrator = [1, 2]\n",
            "got `[1, 2]`",
        ),
    ] {
        let path = dir.join("bad.toml");
        let err = run_file_error(&path, text);
        assert!(
            err.contains("expected a name (a string)") && err.contains(given),
            "{text}: {err}"
        );
        assert!(!err.contains("wanted string or table"), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // An X-Y scenario file: the reason first, toml's location after it.
    let path = dir.join("bad-xy.toml");
    let err = run_file_error(
        &path,
        "name = \"c\"\n[contour]\nkind = \"circle\"\n[x.plant]\nintegrator = 4\n",
    );
    assert!(
        err.contains("expected a name (a string), got `4`") && err.contains("line 5"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn a_toml_error_is_one_line_with_the_reason_first_and_a_huge_input_is_not_echoed() {
    let dir = crate::temp_dir("cli-toml-errors");
    let bad = dir.join("bad.toml");
    let err = run_file_error(
        &bad,
        "name = \"x\"\nduration_s = 1.0\nfoo = 1\n[reference]\nkind = \"cosine\"\n",
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("arrc-sim: error: unknown field `foo`") && err.contains("line 3, column 1"),
        "{err}"
    );
    // 20 MB on one line (the 100 MB case behaves the same, only slower to write).
    let big = dir.join("big.toml");
    let mut text = String::from("name = \"x\"\nduration_s = 1.0\nfoo = \"");
    text.push_str(&"a".repeat(20_000_000));
    text.push_str("\"\n");
    let err = run_file_error(&big, &text);
    assert_eq!(err.lines().count(), 1);
    assert!(err.len() < 1000, "{} bytes", err.len());
    let err = stderr_of(&[
        "run",
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--set",
        &format!("name={}", "b".repeat(100_000)),
        "--set",
        "gamma=1",
    ]);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.len() < 1000 && err.contains("controller.arc"), "{err}");
}

#[test]
fn run_and_paper_share_the_convergence_rule() {
    // ARRC on regulation: the error grows from the first period to the last.
    let out = cli()
        .args(["run", "--scenario", "regulation", "--controller", "arrc"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let s = arrc_sim::Scenario::preset("regulation").unwrap();
    let r = arrc_sim::run(
        &s,
        arrc_sim::ControllerKind::Arrc,
        &arrc_sim::RunOptions::default(),
        arrc_sim::Hooks::default(),
    )
    .unwrap();
    assert!(!r.metrics.converged && arrc_sim::diverges(&r));
    assert!(r.metrics.final_error > 1.5 * r.metrics.transient);
    assert!(text.contains("convergence n/c"), "{text}");
    assert!(!text.contains("convergence 0.0000 s"), "{text}");
    // A converging run prints its time.
    let out = cli()
        .args(["run", "--scenario", "tracking", "--controller", "arc"])
        .args(["--duration", "2"])
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("convergence ") && !text.contains("n/c"),
        "{text}"
    );
}

#[test]
fn a_faulty_preset_runs_from_the_cli_and_faults_can_be_set() {
    let out = cli()
        .args([
            "run",
            "--scenario",
            "tracking-faults",
            "--controller",
            "arc",
        ])
        .args(["--duration", "3"])
        .output()
        .unwrap();
    crate::assert_success(&out);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("held 104"), "{text}");
    let err = stderr_of(&[
        "run",
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--set",
        "faults=[{kind = \"encoder-glitch\", t_s = 1.0, duration_s = 0.001, offset_m = 0.001}, \
         {kind = \"sensor-stuck\", t_s = 1.0, duration_s = 0.0}]",
    ]);
    assert!(err.contains("faults[1].duration_s"), "{err}");
}

/// `--set plant.integrator=...`: both integrators run, each twice with the same bytes on stdout
/// and in the log (deterministic), and an unknown name is refused with the allowed ones.
#[test]
fn set_plant_integrator_runs_both_and_refuses_an_unknown_one() {
    let dir = crate::temp_dir("cli-integrator");
    let run = |value: &str, out: &std::path::Path| {
        cli()
            .args(["run", "--scenario", "noise", "--controller", "arc"])
            .args(["--seed", "5", "--duration", "0.5", "--set"])
            .arg(format!("plant.integrator={value}"))
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    for name in ["rk4x4", "adaptive"] {
        let (pa, pb) = (
            dir.join(format!("{name}-a.mcap")),
            dir.join(format!("{name}-b.mcap")),
        );
        let (a, b) = (run(name, &pa), run(name, &pb));
        assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
        // The same report, but for the line naming the log's path.
        let report = |o: &std::process::Output| {
            let text = String::from_utf8_lossy(&o.stdout).into_owned();
            text.lines()
                .filter(|l| !l.starts_with("log: "))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_eq!(report(&a), report(&b), "{name}");
        let (la, lb) = (std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
        assert!(la == lb, "{name}: the two logs differ");
    }
    let bad = run("euler", &dir.join("euler.mcap"));
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("euler") && err.contains("rk4x4") && err.contains("adaptive"),
        "{err}"
    );
}
