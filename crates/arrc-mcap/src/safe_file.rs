//! Safe replacement of a file: a unique temporary beside the target, renamed over it at the end.
//!
//! * The temporary is created exclusively (`O_CREAT | O_EXCL`, tempfile's
//!   [`tempfile::NamedTempFile`]) in the target's directory under a random name
//!   (`.NAME.XXXXXX.tmp`), so it is never a followed symlink and never shared with another
//!   writer; dropping it removes it.
//! * The target is checked before the temporary is created and again just before the rename:
//!   only a regular file or a missing path is replaced; a symlink, directory, FIFO, socket or
//!   device is refused, and so is any path naming the same file (device and inode) as one of
//!   the protected paths. (Between the second check and the rename another process could still
//!   put something at the path; the rename then replaces that directory entry, never what a
//!   symlink points to.)
//! * Two writers of one path each have their own temporary; each rename is atomic, so the path
//!   ends up holding one complete file, the last one renamed.

use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::error::{Error, Result};

fn refuse(path: &Path, reason: impl Into<String>) -> Error {
    Error::UnsafeTarget {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// `(device, inode)` of an existing file, following symlinks.
#[cfg(unix)]
fn identity(m: &fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (m.dev(), m.ino())
}

/// What kind of non-regular file `ft` is, in words.
fn kind(ft: fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return "a FIFO";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_symlink() {
        "a symbolic link"
    } else if ft.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Checks that `path` may be replaced: missing, or a regular file (not a symlink) that is not
/// one of `protect`.
pub(crate) fn check_target(path: &Path, protect: &[PathBuf]) -> Result<()> {
    let meta = match fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(source) => {
            return Err(Error::Io {
                action: "cannot inspect the log path",
                path: path.to_path_buf(),
                source,
            })
        }
    };
    let ft = meta.file_type();
    if !ft.is_file() {
        return Err(refuse(
            path,
            format!(
                "it is {}; only a regular file or a new path is replaced",
                kind(ft)
            ),
        ));
    }
    for p in protect {
        let Ok(pm) = fs::metadata(p) else {
            continue;
        };
        #[cfg(unix)]
        let same = identity(&pm) == identity(&meta);
        #[cfg(not(unix))]
        let same = {
            let _ = pm;
            matches!((fs::canonicalize(p), fs::canonicalize(path)), (Ok(a), Ok(b)) if a == b)
        };
        if same {
            return Err(refuse(
                path,
                format!(
                    "it is the protected file `{}` (e.g. the run's scenario)",
                    p.display()
                ),
            ));
        }
    }
    Ok(())
}

/// The directory a temporary for `path` goes in.
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Checks `path` and creates the temporary beside it.
pub(crate) fn create_temp(path: &Path, protect: &[PathBuf]) -> Result<NamedTempFile> {
    check_target(path, protect)?;
    let name = path
        .file_name()
        .ok_or_else(|| refuse(path, "it has no file name"))?;
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(name);
    prefix.push(".");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // As `File::create` would (the process umask still applies); tempfile's default is 0600.
        builder.permissions(fs::Permissions::from_mode(0o644));
    }
    builder
        .tempfile_in(parent_dir(path))
        .map_err(|source| Error::Io {
            action: storage_action(&source, "cannot create a temporary log file beside"),
            path: path.to_path_buf(),
            source,
        })
}

/// The error action for an I/O error while writing the log of `path`: disk full is named.
pub(crate) fn storage_action(e: &io::Error, otherwise: &'static str) -> &'static str {
    if e.kind() == io::ErrorKind::StorageFull || e.kind() == io::ErrorKind::QuotaExceeded {
        "no space left on device while writing the log"
    } else {
        otherwise
    }
}

/// Syncs `tmp`, checks `path` again and renames `tmp` over it; then syncs the directory.
pub(crate) fn persist(tmp: NamedTempFile, path: &Path, protect: &[PathBuf]) -> Result<()> {
    tmp.as_file().sync_all().map_err(|source| Error::Io {
        action: storage_action(&source, "cannot sync the log file"),
        path: path.to_path_buf(),
        source,
    })?;
    check_target(path, protect)?;
    tmp.persist(path).map_err(|e| Error::Io {
        action: "cannot move the finished log to",
        path: path.to_path_buf(),
        source: e.error,
    })?;
    // Make the rename durable; a failure here loses nothing already written.
    if let Ok(dir) = File::open(parent_dir(path)) {
        let _ = dir.sync_all();
    }
    Ok(())
}
