//! Integration tests of arrc-sim: one test binary with a module per area.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod cli;
mod closed_loop;
mod design;
mod disturbance;
mod faults;
mod fuzz_props;
mod hostile;
mod mcap_corrupt;
mod mcap_roundtrip;
mod mcap_safe;
mod metrics;
mod plant;
mod scenario;
mod sensors;
mod sweep;
mod xy;
mod xy_log;
mod xy_sweep;

/// The `arrc-sim` binary under test, as a command to give arguments.
pub fn cli() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_arrc-sim"))
}

/// Asserts that a finished command exited 0, showing its stderr when it did not.
pub fn assert_success(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A fresh, empty directory under cargo's per-target temporary directory.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("arrc-sim-tests")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Mounts a 64 KiB tmpfs on `dir` (a disk that fills at once); `false` where mounting is not
/// allowed (not root), and the caller's disk-full case is then skipped with a message.
pub fn mount_small_tmpfs(dir: &std::path::Path) -> bool {
    std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(dir)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// |a − b| ≤ tol · max(|a|, |b|, floor).
pub fn close(a: f64, b: f64, tol: f64, floor: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(floor)
}
