//! The README's contouring table against the code: `arrc_sim::contouring_table(10)` (what
//! `arrc-sim contouring` prints) must be the table between the README's markers.
//! `ARRC_REGEN=1 cargo test --test contouring` rewrites the README's copy after a change that
//! moves the numbers (a new integrator, new defaults).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

const BEGIN: &str = "<!-- contouring table: `arrc-sim contouring`; regenerate with `ARRC_REGEN=1 cargo test --test contouring` -->\n";
const END: &str = "<!-- end of the contouring table -->";

#[test]
fn the_readme_contouring_table_is_what_the_code_prints() {
    let table = arrc_sim::contouring_table(10).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let start = readme
        .find(BEGIN)
        .expect("README.md has the contouring table's marker")
        + BEGIN.len();
    let end = start
        + readme[start..]
            .find(END)
            .expect("README.md has the table's end marker");
    if std::env::var_os("ARRC_REGEN").is_some() {
        let new = format!("{}{}{}", &readme[..start], table, &readme[end..]);
        std::fs::write(&path, new).unwrap();
        return;
    }
    let committed = &readme[start..end];
    assert!(
        committed == table,
        "README.md's contouring table is not what the code prints now; regenerate it with \
         `ARRC_REGEN=1 cargo test --test contouring` and update the text around it.\n\
         now:\n{table}\ncommitted:\n{committed}"
    );
}
