//! `arrc_sim::mcap_log::LogWriter`: safe writes (issue 11 item 4).

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use arrc_sim::mcap_log::Error;
use arrc_sim::mcap_log::{read_log, LogWriter, ReadLimits, WriteOptions};

use crate::mcap_roundtrip::{metadata, row, specs, write_log};
use crate::temp_dir;

/// Names in `dir` other than `keep`.
fn leftovers(dir: &Path, keep: &[&str]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect()
}

fn refused(path: &Path, options: &WriteOptions) -> String {
    let e = LogWriter::create(path, &specs(), &BTreeMap::new(), options).unwrap_err();
    assert!(matches!(e, Error::UnsafeTarget { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    msg
}

#[test]
fn replaces_a_regular_file_atomically() {
    let dir = temp_dir("mcap_safe_regular");
    let path = dir.join("run.mcap");
    std::fs::write(&path, b"old").unwrap();
    write_log(&path, 10, &WriteOptions::default());
    assert_eq!(
        read_log(&path, &ReadLimits::default()).unwrap().topics["/plant"].len(),
        10
    );
    assert!(leftovers(&dir, &["run.mcap"]).is_empty());
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let reference = dir.join("reference");
        std::fs::File::create(&reference).unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(
            mode(&path),
            mode(&reference) & 0o644,
            "as File::create, without exec"
        );
    }
}

#[test]
fn refuses_symlink_directory_fifo_and_device() {
    let dir = temp_dir("mcap_safe_special");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"keep me").unwrap();
    let link = dir.join("link.mcap");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    assert!(refused(&link, &WriteOptions::default()).contains("symbolic link"));
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");

    let sub = dir.join("sub.mcap");
    std::fs::create_dir(&sub).unwrap();
    assert!(refused(&sub, &WriteOptions::default()).contains("a directory"));

    let fifo = dir.join("fifo.mcap");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        assert!(refused(&fifo, &WriteOptions::default()).contains("a FIFO"));
    } else {
        eprintln!("SKIPPED: mkfifo not available");
    }
    let dev = dir.join("null.mcap");
    let made = Command::new("mknod")
        .arg(&dev)
        .args(["c", "1", "3"])
        .status();
    if made.is_ok_and(|s| s.success()) {
        assert!(refused(&dev, &WriteOptions::default()).contains("character device"));
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::symlink_metadata(&dev)
            .unwrap()
            .file_type()
            .is_char_device());
    } else {
        eprintln!("SKIPPED: mknod not permitted");
    }
    // Nothing but what the test made.
    let mut left = leftovers(&dir, &[]);
    left.sort();
    assert!(left.iter().all(|n| !n.ends_with(".tmp")), "{left:?}");
}

#[test]
fn a_stale_partial_symlink_is_never_followed() {
    let dir = temp_dir("mcap_safe_stale");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"keep me").unwrap();
    std::os::unix::fs::symlink(&victim, dir.join("y.mcap.partial")).unwrap();
    write_log(&dir.join("y.mcap"), 5, &WriteOptions::default());
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep me");
    assert!(read_log(&dir.join("y.mcap"), &ReadLimits::default()).is_ok());
}

#[test]
fn never_replaces_a_protected_file() {
    let dir = temp_dir("mcap_safe_protect");
    let scenario = dir.join("mine.toml");
    std::fs::write(&scenario, b"[plant]\n").unwrap();
    let hard = dir.join("hard.mcap");
    std::fs::hard_link(&scenario, &hard).unwrap();
    let options = WriteOptions {
        protect: vec![scenario.clone()],
        ..WriteOptions::default()
    };
    for target in [
        scenario.clone(),
        dir.join(".").join("mine.toml"),
        dir.join("..")
            .join(dir.file_name().unwrap())
            .join("mine.toml"),
        hard,
    ] {
        assert!(
            refused(&target, &options).contains("protected"),
            "{target:?}"
        );
    }
    // Another file in the same directory is fine.
    let mut w = LogWriter::create(&dir.join("ok.mcap"), &specs(), &metadata(), &options).unwrap();
    w.write(0, 0, &row(0, 0)).unwrap();
    w.finish().unwrap();
    assert_eq!(std::fs::read(&scenario).unwrap(), b"[plant]\n");
}

#[test]
fn dropping_an_unfinished_writer_leaves_the_old_file() {
    let dir = temp_dir("mcap_safe_drop");
    let path = dir.join("run.mcap");
    std::fs::write(&path, b"old").unwrap();
    {
        let mut w =
            LogWriter::create(&path, &specs(), &metadata(), &WriteOptions::default()).unwrap();
        for k in 0..1000 {
            w.write(0, k, &row(0, k)).unwrap();
        }
        assert_eq!(
            leftovers(&dir, &["run.mcap"]).len(),
            1,
            "the temporary exists"
        );
    }
    assert_eq!(std::fs::read(&path).unwrap(), b"old");
    assert!(leftovers(&dir, &["run.mcap"]).is_empty());
}

#[test]
fn concurrent_writers_leave_one_complete_log() {
    let dir = temp_dir("mcap_safe_race");
    let path = dir.join("race.mcap");
    for trial in 0..3 {
        let handles: Vec<_> = (0..4u64)
            .map(|i| {
                let path = path.clone();
                std::thread::spawn(move || {
                    let mut w =
                        LogWriter::create(&path, &specs(), &metadata(), &WriteOptions::default())
                            .unwrap();
                    for k in 0..(2000 + 500 * i) {
                        w.write(0, k, &row(0, k)).unwrap();
                        w.write(1, k, &row(1, k)).unwrap();
                    }
                    w.finish().unwrap();
                })
            })
            .collect();
        for h in handles {
            h.join().unwrap();
        }
        let log = read_log(&path, &ReadLimits::default()).unwrap();
        let n = log.topics["/plant"].len() as u64;
        assert!([2000, 2500, 3000, 3500].contains(&n), "trial {trial}: {n}");
        assert_eq!(log.topics["/control"].len() as u64, n);
        assert!(leftovers(&dir, &["race.mcap"]).is_empty());
    }
}

/// Disk full on a 64 KiB tmpfs (needs root; skipped visibly otherwise).
#[test]
fn disk_full_is_an_io_error_naming_the_path_and_leaves_nothing() {
    let dir = temp_dir("mcap_safe_full");
    if !crate::mount_small_tmpfs(&dir) {
        eprintln!("SKIPPED: cannot mount a tmpfs (not root?): disk-full case not tested");
        return;
    }
    let path = dir.join("full.mcap");
    let result = (|| -> arrc_sim::mcap_log::Result<()> {
        let options = WriteOptions {
            chunk_size: 4096,
            ..WriteOptions::default()
        };
        let mut w = LogWriter::create(&path, &specs(), &metadata(), &options)?;
        for k in 0..100_000 {
            w.write(0, k, &row(0, k))?;
            w.write(1, k, &row(1, k))?;
        }
        w.finish().map(drop)
    })();
    let left = leftovers(&dir, &[]);
    let _ = Command::new("umount").arg(&dir).status();
    let e = result.unwrap_err();
    let msg = e.to_string();
    eprintln!("disk full: {msg}");
    assert!(msg.contains("no space left on device"), "{msg}");
    assert!(msg.contains("full.mcap"), "{msg}");
    match &e {
        Error::Io { source, .. } => {
            assert_eq!(source.kind(), std::io::ErrorKind::StorageFull)
        }
        other => panic!("not Error::Io: {other:?}"),
    }
    assert!(left.is_empty(), "temporary left behind: {left:?}");
}
