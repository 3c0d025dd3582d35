//! ARCHITECTURE.md against the repository: its table of arrc-sim's files lists every file (and
//! no file that is gone), its import order holds (no folder imports one below it), and every
//! path it names exists.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn architecture() -> String {
    std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md")
}

/// The backticked words of `text` (`` `a` `` → `a`).
fn ticked(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// The rows of the table under "## arrc-sim's files": (folder, files).
fn layout_rows(doc: &str) -> Vec<(String, BTreeSet<String>)> {
    let section = doc
        .split("\n## arrc-sim's files\n")
        .nth(1)
        .expect("ARCHITECTURE.md has a section `## arrc-sim's files`");
    let section = section.split("\n## ").next().unwrap_or(section);
    section
        .lines()
        .filter(|l| l.starts_with("| `src/"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let folder = ticked(cells[1])[0].to_string();
            let files = ticked(cells[3])
                .into_iter()
                .filter(|f| f.ends_with(".rs"))
                .map(str::to_string)
                .collect();
            (folder, files)
        })
        .collect()
}

/// The `.rs` files directly in `dir`, and its sub-folders.
fn listing(dir: &Path) -> (BTreeSet<String>, BTreeSet<String>) {
    let (mut files, mut folders) = (BTreeSet::new(), BTreeSet::new());
    for entry in std::fs::read_dir(dir).unwrap() {
        let entry = entry.unwrap();
        let name = entry.file_name().to_string_lossy().into_owned();
        if entry.file_type().unwrap().is_dir() {
            folders.insert(name);
        } else if name.ends_with(".rs") {
            files.insert(name);
        }
    }
    (files, folders)
}

#[test]
fn the_layout_table_lists_every_file_of_arrc_sim() {
    let src = root().join("crates/arrc-sim/src");
    let rows = layout_rows(&architecture());
    assert!(rows.len() >= 2, "no layout rows found");
    let listed: BTreeSet<&str> = rows.iter().map(|(f, _)| f.as_str()).collect();
    let (_, folders) = listing(&src);
    for folder in &folders {
        let key = format!("src/{folder}/");
        assert!(
            listed.contains(key.as_str()),
            "ARCHITECTURE.md: folder {key} is not in the layout table"
        );
    }
    for (folder, files) in &rows {
        let dir = root().join("crates/arrc-sim").join(folder);
        let (actual, _) = listing(&dir);
        // `mod.rs` is a folder's index: listed or not.
        let actual: BTreeSet<String> = actual.into_iter().filter(|f| f != "mod.rs").collect();
        let files: BTreeSet<String> = files.iter().filter(|f| *f != "mod.rs").cloned().collect();
        assert_eq!(
            files, actual,
            "ARCHITECTURE.md: the files of {folder} (left: listed, right: on disk)"
        );
    }
}

/// The `crate::<module>` paths `file` uses in code (comments left out).
fn crate_paths(file: &Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(file).unwrap();
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for part in code.split("crate::").skip(1) {
            let module: String = part
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            out.insert(module);
        }
    }
    out
}

#[test]
fn folders_import_only_those_above_them() {
    // The order of ARCHITECTURE.md: each folder may use only those before it.
    let order = ["world", "controllers", "scenario", "run"];
    let src = root().join("crates/arrc-sim/src");
    for (i, folder) in order.iter().enumerate() {
        let below: Vec<&str> = order[i + 1..]
            .iter()
            .copied()
            .chain(["sweep", "experiments", "contouring", "mcap_log"])
            .filter(|m| !(*folder == "run" && *m == "mcap_log"))
            .collect();
        let (files, _) = listing(&src.join(folder));
        for f in files {
            let used = crate_paths(&src.join(folder).join(&f));
            for m in &below {
                assert!(
                    !used.contains(*m),
                    "src/{folder}/{f} imports crate::{m}, which ARCHITECTURE.md puts below it"
                );
            }
        }
    }
}

#[test]
fn every_path_named_exists() {
    let doc = architecture();
    let mut checked = 0;
    for word in ticked(&doc) {
        let is_path = ["crates/", "docs/", "tests/", "benches/", "examples/"]
            .iter()
            .any(|p| word.starts_with(p));
        if !is_path || word.contains('<') || word.contains(' ') {
            continue;
        }
        assert!(
            root().join(word).exists(),
            "ARCHITECTURE.md names `{word}`, which does not exist"
        );
        checked += 1;
    }
    for link in doc.split("](").skip(1) {
        let target = link.split(')').next().unwrap_or("");
        let path = target.split('#').next().unwrap_or("");
        if path.is_empty() || path.starts_with("http") {
            continue;
        }
        assert!(
            root().join(path).exists(),
            "ARCHITECTURE.md links `{path}`, which does not exist"
        );
        checked += 1;
    }
    assert!(
        checked >= 10,
        "only {checked} paths found: did the page change form?"
    );
}
