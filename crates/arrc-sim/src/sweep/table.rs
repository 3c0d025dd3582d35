//! The table of a sweep as CSV (RFC 4180): one header line, one line per run in grid order.

use std::io::Write;

use crate::error::{Result, SimError};

use super::driver::SweepRow;
use super::plan::Sweep;

/// A grid value as a cell: strings as they are, everything else as TOML (`25.0`, `[1.0, 2.0]`).
pub fn value_cell(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn quoted(cell: &str) -> String {
    if cell.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", cell.replace('"', "\"\""))
    } else {
        cell.to_string()
    }
}

/// Writes the table of `sweep`: its [`Sweep::header`], then the [`Cell`](crate::Cell)s of
/// each row, floats as the shortest decimal
/// that reads back to the same `f64` (so the CSV is bit-exact), flags as `true`/`false`, lines
/// ending in `\n`.
pub fn write_csv(mut out: impl Write, sweep: &Sweep, rows: &[SweepRow]) -> std::io::Result<()> {
    let header: Vec<String> = sweep.header().iter().map(|c| quoted(c)).collect();
    writeln!(out, "{}", header.join(","))?;
    for r in rows {
        let mut cells = vec![r.run.to_string()];
        cells.extend(r.values.iter().map(|v| quoted(&value_cell(v))));
        cells.push(r.row.seed.to_string());
        cells.extend(r.row.scalars.cells().iter().map(ToString::to_string));
        writeln!(out, "{}", cells.join(","))?;
    }
    out.flush()
}

/// [`write_csv`] to a file, written like the MCAP logs
/// ([`ReplacingFile`](crate::mcap_log::ReplacingFile)): to a temporary beside `path`, renamed
/// over it only when complete, so an interrupted or failed write leaves the previous file as it
/// was and two writers leave one complete table. Only a missing path or a regular file that is
/// none of `protect` (the spec and scenario files, by device and inode) is replaced; a
/// symlink, FIFO, directory or device is refused ([`SimError::Log`]).
pub fn write_csv_file(
    path: impl AsRef<std::path::Path>,
    sweep: &Sweep,
    rows: &[SweepRow],
    protect: &[std::path::PathBuf],
) -> Result<std::path::PathBuf> {
    let path = path.as_ref();
    let mut file = crate::mcap_log::ReplacingFile::create(path, protect)?;
    write_csv(&mut file, sweep, rows).map_err(|source| SimError::Io {
        action: if source.kind() == std::io::ErrorKind::StorageFull {
            "no space left on device while writing the sweep table"
        } else {
            "cannot write the sweep table"
        },
        path: path.to_path_buf(),
        source,
    })?;
    Ok(file.commit()?)
}
