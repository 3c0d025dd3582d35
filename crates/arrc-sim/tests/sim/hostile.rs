//! Hostile input, round three: the sweep table, input limits, escaping, interrupted runs.
//!
//! `ARRC_SIM_UNDER_TEST=/path/to/arrc-sim` runs these cases against another build of the
//! binary (how they were shown to fail before their fixes).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> PathBuf {
    std::env::var_os("ARRC_SIM_UNDER_TEST")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_arrc-sim")))
}

fn cli() -> Command {
    Command::new(bin())
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A two-run sweep spec in `dir` (`sw.toml`) over a scenario file `s.toml`.
fn two_run_sweep(dir: &Path) -> PathBuf {
    let scenario = arrc_sim::Scenario::preset("tracking").unwrap();
    std::fs::write(dir.join("s.toml"), scenario.to_toml_string().unwrap()).unwrap();
    let spec = dir.join("sw.toml");
    std::fs::write(
        &spec,
        "scenario = \"s.toml\"\ncontroller = \"arc\"\nduration_s = 0.05\n\
         [grid]\nk = [10.0, 20.0]\n",
    )
    .unwrap();
    spec
}

fn sweep(dir: &Path, extra: &[&str]) -> Output {
    cli()
        .current_dir(dir)
        .args(["sweep", "sw.toml"])
        .args(extra)
        .output()
        .unwrap()
}

fn is_table(t: &str, rows: usize) -> bool {
    let lines: Vec<&str> = t.lines().collect();
    lines.len() == rows + 1
        && lines[0].starts_with("run,k,seed,")
        && lines[1..]
            .iter()
            .enumerate()
            .all(|(i, l)| l.starts_with(&format!("{i},")))
        && !t.contains('\0')
}

#[test]
fn the_table_never_replaces_the_spec_the_scenario_a_symlink_or_a_fifo() {
    let dir = crate::temp_dir("hostile-table-targets");
    two_run_sweep(&dir);
    for target in ["sw.toml", "s.toml"] {
        let before = std::fs::read(dir.join(target)).unwrap();
        let o = sweep(&dir, &["--out", target]);
        assert!(!o.status.success(), "--out {target} succeeded");
        let err = text(&o.stderr);
        assert!(err.contains("protected") && err.contains(target), "{err}");
        assert_eq!(
            std::fs::read(dir.join(target)).unwrap(),
            before,
            "{target} changed"
        );
    }
    // A symlink at the target is refused; what it points to is left as it was.
    std::fs::write(dir.join("precious"), "keep me").unwrap();
    std::os::unix::fs::symlink("precious", dir.join("link.csv")).unwrap();
    let o = sweep(&dir, &["--out", "link.csv"]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("symbolic link"),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("precious")).unwrap(),
        "keep me"
    );
    // A FIFO is refused at once (no reader needed to find out).
    let fifo = dir.join("fifo.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let start = std::time::Instant::now();
    let mut child = cli()
        .current_dir(&dir)
        .args(["sweep", "sw.toml", "--out", "fifo.csv"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed().as_secs() > 60 {
            child.kill().unwrap();
            panic!("the sweep hangs on a FIFO");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(!status.success());
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert!(err.contains("FIFO"), "{err}");
}

#[test]
fn the_table_is_refused_over_a_log_of_the_same_sweep() {
    let dir = crate::temp_dir("hostile-table-log");
    two_run_sweep(&dir);
    std::fs::create_dir(dir.join("logs")).unwrap();
    let o = sweep(&dir, &["--logs", "logs", "--out", "logs/run-0001.mcap"]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("--out") && err.contains("run-0001.mcap"),
        "{err}"
    );
    assert!(!dir.join("logs/run-0001.mcap").exists());
    // Another name in the folder is fine.
    let o = sweep(&dir, &["--logs", "logs", "--out", "logs/table.csv"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let log = arrc_sim::mcap_log::read_log(&dir.join("logs/run-0001.mcap"), &Default::default());
    assert!(log.is_ok(), "{log:?}");
}

#[test]
fn two_sweeps_writing_one_table_leave_one_complete_table() {
    let dir = crate::temp_dir("hostile-table-race");
    two_run_sweep(&dir);
    for _ in 0..3 {
        let spawn = || {
            cli()
                .current_dir(&dir)
                .args(["sweep", "sw.toml", "--out", "t.csv", "--jobs", "1"])
                .output()
        };
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(spawn);
            let b = s.spawn(spawn);
            (a.join().unwrap().unwrap(), b.join().unwrap().unwrap())
        });
        assert!(a.status.success() && b.status.success());
        let t = std::fs::read_to_string(dir.join("t.csv")).unwrap();
        assert!(is_table(&t, 2), "{t:?}");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_table_that_cannot_be_written_leaves_the_rows_on_stdout() {
    let dir = crate::temp_dir("hostile-table-lost");
    two_run_sweep(&dir);
    let o = sweep(&dir, &["--out", "missing/t.csv"]);
    assert!(!o.status.success());
    assert!(
        text(&o.stderr).contains("missing/t.csv"),
        "{}",
        text(&o.stderr)
    );
    assert!(is_table(&text(&o.stdout), 2), "{}", text(&o.stdout));
    // A log that is refused (a directory at its path) stops the sweep before that run; the
    // row of the run before it is printed, no table is written.
    std::fs::create_dir_all(dir.join("logs/run-0001.mcap")).unwrap();
    let o = sweep(&dir, &["--logs", "logs", "--out", "t.csv", "--jobs", "1"]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("directory") && err.contains("finished"),
        "{err}"
    );
    assert!(is_table(&text(&o.stdout), 1), "{}", text(&o.stdout));
    assert!(
        !dir.join("t.csv").exists(),
        "a table of a failed sweep was written"
    );
}

/// `/dev/full`-like failure: a tmpfs of 64 KiB (root only; skipped otherwise, as in
/// `mcap_safe.rs`).
#[test]
fn a_full_disk_keeps_the_previous_table_and_prints_the_rows() {
    let dir = crate::temp_dir("hostile-table-full");
    two_run_sweep(&dir);
    let mnt = dir.join("mnt");
    std::fs::create_dir(&mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=8k", "tmpfs"])
        .arg(&mnt)
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("SKIPPED: cannot mount a tmpfs (not root?): disk-full case not tested");
        return;
    }
    // A previous table, then fill the disk but for a few bytes.
    std::fs::write(mnt.join("t.csv"), "previous\n").unwrap();
    let _ = std::fs::write(mnt.join("filler"), vec![b'x'; 8192]);
    let spec = dir.join("big.toml");
    std::fs::write(
        &spec,
        "scenario = \"s.toml\"\ncontroller = \"arc\"\nduration_s = 0.01\nseeds = 200\n\
         [grid]\nk = [10.0, 20.0]\n",
    )
    .unwrap();
    let o = cli()
        .current_dir(&dir)
        .args(["sweep", "big.toml", "--out", "mnt/t.csv"])
        .output()
        .unwrap();
    let previous = std::fs::read_to_string(mnt.join("t.csv"));
    let left: Vec<_> = std::fs::read_dir(&mnt)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    let _ = Command::new("umount").arg(&mnt).status();
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(err.contains("no space left on device"), "{err}");
    assert_eq!(previous.unwrap(), "previous\n");
    assert_eq!(left.len(), 2, "temporary left behind: {left:?}");
    assert!(is_table(&text(&o.stdout), 400));
}

#[test]
fn absurd_jobs_are_refused_and_jobs_never_exceed_the_runs() {
    let dir = crate::temp_dir("hostile-jobs");
    two_run_sweep(&dir);
    for jobs in ["100000", "18446744073709551615"] {
        let start = std::time::Instant::now();
        let o = sweep(&dir, &["--jobs", jobs]);
        assert!(start.elapsed().as_secs() < 60);
        assert!(!o.status.success(), "--jobs {jobs} accepted");
        let err = text(&o.stderr);
        assert!(err.contains("jobs") && err.contains("1024"), "{err}");
    }
    let o = sweep(&dir, &["--jobs", "1024"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(is_table(&text(&o.stdout), 2));
}

/// Sends `signal` to a `run --out` of `scenario` (`--scenario NAME --controller NAME`) once its
/// temporary exists; the target keeps its previous content and no temporary is left.
pub(crate) fn interrupted_run_leaves_nothing(signal: &str, scenario: &[&str]) {
    let dir = crate::temp_dir(&format!("hostile-signal-{signal}"));
    std::fs::write(dir.join("r.mcap"), "previous").unwrap();
    let mut child = cli()
        .current_dir(&dir)
        .arg("run")
        .args(scenario)
        .args(["--duration", "600", "--out", "r.mcap"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let temp = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
    };
    let start = std::time::Instant::now();
    while !temp() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(temp(), "no temporary appeared");
    std::thread::sleep(std::time::Duration::from_millis(200));
    assert!(Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let status = child.wait().unwrap();
    assert!(!status.success());
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left.len(), 1, "{signal}: left {left:?}");
    assert_eq!(
        std::fs::read_to_string(dir.join("r.mcap")).unwrap(),
        "previous"
    );
}

#[test]
fn sigint_sigterm_and_sighup_remove_the_temporaries() {
    for signal in ["INT", "TERM", "HUP"] {
        interrupted_run_leaves_nothing(signal, &["--scenario", "tracking", "--controller", "arc"]);
    }
}

fn run_args(args: &[&str]) -> Output {
    cli().arg("run").args(args).output().unwrap()
}

#[test]
fn absurd_controller_parameters_are_refused_naming_them() {
    for (controller, set, name) in [
        ("arc", "k=1e300", "k"),
        ("arc", "epsilon=1e-300", "epsilon"),
        ("pid", "kp=1e300", "kp"),
    ] {
        let o = run_args(&[
            "--scenario",
            "tracking",
            "--controller",
            controller,
            "--set",
            set,
        ]);
        assert!(!o.status.success(), "{set} accepted: {}", text(&o.stdout));
        let err = text(&o.stderr);
        assert!(
            err.contains(&format!("`{name}`")) && err.contains("1e"),
            "{err}"
        );
    }
}

#[test]
fn special_and_oversized_scenario_and_spec_files_are_refused_at_once() {
    let dir = crate::temp_dir("hostile-input-files");
    let fifo = dir.join("s.toml");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let big = dir.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(3 << 30).unwrap(); // sparse: 3 GiB, nothing on disk
    let fifo = fifo.to_str().unwrap();
    let big = big.to_str().unwrap();
    for path in ["/dev/zero", "/dev/urandom", fifo, big] {
        let start = std::time::Instant::now();
        let o = run_args(&["--scenario", path, "--controller", "arc"]);
        assert!(
            start.elapsed().as_secs() < 20,
            "{path} took {:?}",
            start.elapsed()
        );
        assert!(!o.status.success());
        let err = text(&o.stderr);
        assert!(
            err.contains("not a regular file") || err.contains("at most 16777216 bytes"),
            "{path}: {err}"
        );
        let o = cli().args(["sweep", path]).output().unwrap();
        assert!(!o.status.success());
        assert!(text(&o.stderr).contains(path), "{}", text(&o.stderr));
    }
}

#[test]
fn control_characters_are_escaped_in_everything_printed() {
    let dir = crate::temp_dir("hostile-escapes");
    let mut s = arrc_sim::Scenario::preset("tracking").unwrap();
    s.name = "evil\u{1b}]0;owned\u{7}\u{1b}[2J".into();
    s.duration_s = 0.05;
    let path = dir.join("evil.toml");
    std::fs::write(&path, s.to_toml_string().unwrap()).unwrap();
    let o = run_args(&["--scenario", path.to_str().unwrap(), "--controller", "arc"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(!out.contains('\u{1b}') && !out.contains('\u{7}'), "{out:?}");
    assert!(out.contains("evil\\u{1b}]0;owned"), "{out}");
    let o = run_args(&[
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--set",
        "\u{1b}[2J=1",
    ]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        !err.contains('\u{1b}') && err.contains("\\u{1b}[2J"),
        "{err:?}"
    );
}

#[test]
fn a_set_with_a_line_break_is_refused_and_faults_are_capped() {
    let o = run_args(&[
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--set",
        "k=1.0\nfoo=2",
    ]);
    assert!(!o.status.success(), "{}", text(&o.stdout));
    assert!(text(&o.stderr).contains("--set"), "{}", text(&o.stderr));
    let dir = crate::temp_dir("hostile-faults");
    let mut s = arrc_sim::Scenario::preset("tracking-faults").unwrap();
    let one = s.faults[0];
    s.faults = vec![one; arrc_sim::MAX_FAULTS + 1];
    let path = dir.join("many.toml");
    std::fs::write(&path, s.to_toml_string().unwrap()).unwrap();
    let start = std::time::Instant::now();
    let o = run_args(&["--scenario", path.to_str().unwrap(), "--controller", "arc"]);
    assert!(start.elapsed().as_secs() < 20);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("faults") && err.contains("at most 1000"),
        "{err}"
    );
}

#[test]
fn messages_name_the_right_thing() {
    // A negative duration is a value, not an unknown flag.
    let o = run_args(&[
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--duration",
        "-1",
    ]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("duration") && !err.contains("unexpected argument"),
        "{err}"
    );
    // A run shorter than one period reports no convergence time.
    let o = run_args(&[
        "--scenario",
        "tracking",
        "--controller",
        "arc",
        "--duration",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(
        out.contains("convergence n/a") && !out.contains("convergence 0.0000 s"),
        "{out}"
    );
    // A sensor stuck from the start: a constant error is nothing that converged.
    let o = run_args(&[
        "--scenario",
        "regulation",
        "--controller",
        "arc",
        "--duration",
        "0.3",
        "--set",
        "faults=[{kind = \"sensor-stuck\", t_s = 0.0, duration_s = 1.0}]",
    ]);
    let out = text(&o.stdout);
    assert!(
        !out.contains("convergence 0.0000 s"),
        "{out}{}",
        text(&o.stderr)
    );
}

#[test]
fn an_interrupted_paper_leaves_no_manifest_and_no_temporary() {
    let dir = crate::temp_dir("hostile-paper");
    let manifest = dir.join("manifest.toml");
    std::fs::write(&manifest, "profile = \"paper\"\n").unwrap();
    let mut child = cli()
        .args(["paper", "--out-dir"])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let temp = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
    };
    let start = std::time::Instant::now();
    while !temp() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert!(Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    assert!(!child.wait().unwrap().success());
    assert!(
        !manifest.exists(),
        "the previous run's manifest is still there"
    );
    assert!(!temp(), "a temporary is left");
}

#[test]
fn a_huge_grid_is_refused_naming_its_runs_and_memory() {
    let dir = crate::temp_dir("hostile-huge-grid");
    let scenario = arrc_sim::Scenario::preset("tracking").unwrap();
    std::fs::write(dir.join("s.toml"), scenario.to_toml_string().unwrap()).unwrap();
    let list = |n: usize| {
        (0..n)
            .map(|i| format!("{:.4}", 1.0 + i as f64 * 1e-4))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // 10^4 × 10^3 = 10^7 grid points: refused before any point is checked.
    std::fs::write(
        dir.join("sw.toml"),
        format!(
            "scenario = \"s.toml\"\ncontroller = \"arc\"\nduration_s = 0.05\n\
             [grid]\nk = [{}]\nkp = [{}]\n",
            list(10_000),
            list(1_000)
        ),
    )
    .unwrap();
    let o = sweep(&dir, &[]);
    assert!(!o.status.success(), "{}", text(&o.stdout));
    let err = text(&o.stderr);
    assert!(
        err.contains("10000000 runs") && err.contains("GiB") && err.contains("at most 100000"),
        "{err}"
    );
    // A normal sweep still runs.
    let dir = crate::temp_dir("hostile-normal-grid");
    two_run_sweep(&dir);
    let o = sweep(&dir, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(is_table(&text(&o.stdout), 2), "{}", text(&o.stdout));
}

#[test]
fn fault_errors_name_the_fault_and_no_controller_parameters() {
    let set = |faults: &str| {
        let o = run_args(&[
            "--scenario",
            "tracking",
            "--controller",
            "arc",
            "--duration",
            "0.01",
            "--set",
            faults,
        ]);
        assert!(!o.status.success(), "{}", text(&o.stdout));
        text(&o.stderr)
    };
    // A type error in a fault is about the fault, not the controller's parameters.
    let err = set("faults=[{kind=\"encoder-glitch\", t_s=\"x\", duration_s=0.1, offset_m=0.001}]");
    assert!(
        err.contains("faults[0].t_s") && !err.contains("parameters are"),
        "{err}"
    );
    // The kind's own field is named too, and an unknown field is called unknown, not mistyped.
    let err = set("faults=[{kind=\"encoder-glitch\", t_s=0.1, duration_s=0.1, offset_m=true}]");
    assert!(err.contains("faults[0].offset_m"), "{err}");
    let err = set("faults=[{kind=\"sensor-stuck\", t_s=0.1, duration_s=0.1, note=\"x\"}]");
    assert!(
        err.contains("faults[0]") && err.contains("unknown field") && err.contains("note"),
        "{err}"
    );
    // An unknown kind names its fault's index.
    let err = set(
        "faults=[{kind=\"encoder-glitch\", t_s=0.1, duration_s=0.1, offset_m=0.001}, \
         {kind=\"nope\", t_s=0.1, duration_s=0.1}]",
    );
    assert!(
        err.contains("faults[1]") && err.contains("nope") && !err.contains("parameters are"),
        "{err}"
    );
    // The same in a scenario file.
    let dir = crate::temp_dir("hostile-fault-kind");
    let path = dir.join("f.toml");
    std::fs::write(
        &path,
        "name = \"f\"\nduration_s = 0.01\n\
         [[faults]]\nkind = \"sensor-stuck\"\nt_s = 0.0\nduration_s = 0.1\n\
         [[faults]]\nkind = \"zap\"\nt_s = 0.0\nduration_s = 0.1\n",
    )
    .unwrap();
    let o = run_args(&["--scenario", path.to_str().unwrap(), "--controller", "arc"]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(err.contains("faults[1]") && err.contains("zap"), "{err}");
    // A mistyped parameter still lists the controller's parameters.
    let err = set("kk=1");
    assert!(
        err.contains("parameters are") && err.contains("theta_max"),
        "{err}"
    );
}

#[test]
fn too_many_q_taps_name_q_and_the_count_written() {
    let q = format!("q=[{}]", vec!["0.01"; 19].join(", "));
    let o = run_args(&[
        "--scenario",
        "tracking",
        "--controller",
        "arrc",
        "--duration",
        "0.01",
        "--set",
        &q,
    ]);
    assert!(!o.status.success(), "{}", text(&o.stdout));
    let err = text(&o.stderr);
    assert!(
        err.contains("parameter `q` has 19 taps")
            && err.contains("at most 17")
            && !err.contains("length 18"),
        "{err}"
    );
}
