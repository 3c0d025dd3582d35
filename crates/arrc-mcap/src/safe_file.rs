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
//! * Every live temporary is listed in a process-wide registry until it is renamed or dropped,
//!   so that a signal handler can remove them before the process exits
//!   ([`remove_temporaries`]; a killed process cannot run destructors).
//!
//! The log writer uses this module; [`ReplacingFile`] gives the same rules to any other file
//! (arrc-sim's sweep table).

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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

/// The paths of the live temporaries of this process (see [`remove_temporaries`]).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Set by [`remove_temporaries`]: no temporary is created after it.
static STOPPING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes every temporary file this process has open for a log or a [`ReplacingFile`] and
/// not yet renamed; returns how many it removed. For a signal handler's thread (SIGINT,
/// SIGTERM, SIGHUP) just before the process exits: the targets keep their previous content.
pub fn remove_temporaries() -> usize {
    let paths = {
        let mut l = live();
        STOPPING.store(true, std::sync::atomic::Ordering::SeqCst);
        std::mem::take(&mut *l)
    };
    paths.iter().filter(|p| fs::remove_file(p).is_ok()).count()
}

/// A temporary beside its target, listed in [`LIVE`] while it exists.
pub(crate) struct Temp {
    file: Option<NamedTempFile>,
}

impl Temp {
    fn unregister(&self) {
        if let Some(f) = &self.file {
            let mut l = live();
            if let Some(i) = l.iter().position(|p| p == f.path()) {
                l.swap_remove(i);
            }
        }
    }

    pub(crate) fn as_file(&self) -> &File {
        // Always `Some` until `persist` or `drop` takes it.
        self.file
            .as_ref()
            .map(NamedTempFile::as_file)
            .unwrap_or_else(|| unreachable!())
    }
}

impl Write for Temp {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.file {
            Some(f) => f.write(buf),
            None => Err(io::Error::other("the temporary is gone")),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.file {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        self.unregister();
    }
}

/// Checks that `path` may be replaced: missing, or a regular file (not a symlink) that is not
/// one of `protect`.
pub fn check_target(path: &Path, protect: &[PathBuf]) -> Result<()> {
    let meta = match fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(source) => {
            return Err(Error::Io {
                action: "cannot inspect the target path",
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
pub(crate) fn create_temp(path: &Path, protect: &[PathBuf]) -> Result<Temp> {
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
    // Created and listed under one lock, and none once the process is stopping: a signal's
    // cleanup (`remove_temporaries`, on another thread) cannot miss one being created.
    let mut live = live();
    if STOPPING.load(std::sync::atomic::Ordering::SeqCst) {
        return Err(Error::Io {
            action: "the process is stopping: no temporary file beside",
            path: path.to_path_buf(),
            source: io::Error::from(io::ErrorKind::Interrupted),
        });
    }
    let file = builder
        .tempfile_in(parent_dir(path))
        .map_err(|source| Error::Io {
            action: storage_action(&source, "cannot create a temporary file beside"),
            path: path.to_path_buf(),
            source,
        })?;
    live.push(file.path().to_path_buf());
    Ok(Temp { file: Some(file) })
}

/// The error action for an I/O error while writing the log of `path`: disk full is named.
pub(crate) fn storage_action(e: &io::Error, otherwise: &'static str) -> &'static str {
    if e.kind() == io::ErrorKind::StorageFull || e.kind() == io::ErrorKind::QuotaExceeded {
        "no space left on device while writing"
    } else {
        otherwise
    }
}

/// Syncs `tmp`, checks `path` again and renames `tmp` over it; then syncs the directory.
pub(crate) fn persist(mut tmp: Temp, path: &Path, protect: &[PathBuf]) -> Result<()> {
    tmp.as_file().sync_all().map_err(|source| Error::Io {
        action: storage_action(&source, "cannot sync the file"),
        path: path.to_path_buf(),
        source,
    })?;
    check_target(path, protect)?;
    // Out of the registry before the rename: a signal handler then never removes the target.
    tmp.unregister();
    let Some(file) = tmp.file.take() else {
        return Err(refuse(path, "its temporary is gone"));
    };
    file.persist(path).map_err(|e| Error::Io {
        action: "cannot move the finished file to",
        path: path.to_path_buf(),
        source: e.error,
    })?;
    // Make the rename durable; a failure here loses nothing already written.
    if let Ok(dir) = File::open(parent_dir(path)) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// Any file written like a log: to a temporary beside `path` (the rules of this module),
/// renamed over `path` by [`ReplacingFile::commit`] only when complete; dropped without
/// `commit`, the temporary is removed and `path` is untouched.
pub struct ReplacingFile {
    out: io::BufWriter<Temp>,
    path: PathBuf,
    protect: Vec<PathBuf>,
}

impl std::fmt::Debug for ReplacingFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReplacingFile")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl ReplacingFile {
    /// Checks `path` (a missing path or a regular file that is not one of `protect`, by device
    /// and inode) and creates its temporary ([`Error::UnsafeTarget`], [`Error::Io`]).
    pub fn create(path: impl AsRef<Path>, protect: &[PathBuf]) -> Result<ReplacingFile> {
        let path = path.as_ref();
        let tmp = create_temp(path, protect)?;
        Ok(ReplacingFile {
            out: io::BufWriter::with_capacity(1 << 16, tmp),
            path: path.to_path_buf(),
            protect: protect.to_vec(),
        })
    }

    /// Flushes and syncs the temporary, checks `path` again and renames the temporary over it.
    pub fn commit(self) -> Result<PathBuf> {
        let ReplacingFile { out, path, protect } = self;
        let tmp = out.into_inner().map_err(|e| Error::Io {
            action: storage_action(e.error(), "cannot write"),
            path: path.clone(),
            source: e.into_error(),
        })?;
        persist(tmp, &path, &protect)?;
        Ok(path)
    }
}

impl Write for ReplacingFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
