//! `docs/extending.md` against the sources: the files its tables list for "An obstacle
//! shape" and "A base kind" are the files that dispatch over those kinds, so that the doc
//! cannot drift from the code.
//!
//! Shapes and base kinds are enum variants, so a new one is added in the crates, in every
//! file that handles the kinds in turn. A file dispatches over the kinds when it names two
//! or more of them:
//!
//! - Rust (`crates/*/src`): two or more variants (`Obstacle::Capsule`, `Base::Omni`, ...),
//!   or two or more of the kinds' types in `pub use` items or `add_class::<..>` calls (the
//!   re-exports and the Python registration);
//! - Python (`python/baornn`): two or more of the kinds' classes on `isinstance(..)` lines,
//!   `class` lines (the stub), lines that list a bare name (an import or `__all__`), or as
//!   `baornn.<Class>:` dictionary keys.
//!
//! Every such file must be listed, and every file listed must be one (or be marked
//! "optional" in its row: a hook a kind may leave alone). Paths with a `<placeholder>` are
//! the new kind's own files and are not checked. Outside the workspace (a packaged crate,
//! without the docs or the other crates) there is nothing to check.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// One of the doc's tables and what names its kinds.
struct Concept {
    /// The `## ` heading of the doc's section.
    heading: &'static str,
    /// The Rust enum and its variants.
    rust_enum: &'static str,
    variants: &'static [&'static str],
    /// The kinds' types in Rust (the crates' and the Python classes' structs).
    rust_types: &'static [&'static str],
    /// The kinds' Python classes.
    python_classes: &'static [&'static str],
}

const OBSTACLE: Concept = Concept {
    heading: "An obstacle shape",
    rust_enum: "Obstacle",
    variants: &["Sphere", "Capsule", "Box", "HalfSpace"],
    rust_types: &[
        "Sphere",
        "Capsule",
        "OrientedBox",
        "HalfSpace",
        "PySphere",
        "PyCapsule",
        "PyBox",
        "PyHalfSpace",
    ],
    python_classes: &["Sphere", "Capsule", "Box", "HalfSpace"],
};

const BASE: Concept = Concept {
    heading: "A base kind",
    rust_enum: "Base",
    variants: &["Fixed", "DiffDrive", "Omni", "Rail"],
    rust_types: &[
        "DiffDriveCart",
        "OmniBase",
        "RailBase",
        "PyDiffDriveCart",
        "PyFixedBase",
        "PyOmniBase",
        "PyRailBase",
    ],
    python_classes: &["DiffDriveCart", "FixedBase", "OmniBase", "RailBase"],
};

/// The workspace root, if this crate is built inside it.
fn workspace() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let manifest = fs::read_to_string(root.join("Cargo.toml")).ok()?;
    manifest.contains("[workspace]").then_some(root)
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether `word` occurs in `text` as a whole word (not inside a longer identifier).
fn has_word(text: &str, word: &str) -> bool {
    text.match_indices(word).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + word.len()..].chars().next();
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

/// The words of `words` that occur in `text`.
fn words_in<'a>(text: &str, words: &[&'a str]) -> BTreeSet<&'a str> {
    words
        .iter()
        .copied()
        .filter(|w| has_word(text, w))
        .collect()
}

/// Whether a Rust source dispatches over the concept's kinds.
fn rust_dispatches(source: &str, c: &Concept) -> bool {
    let variants: Vec<String> = c
        .variants
        .iter()
        .map(|v| format!("{}::{v}", c.rust_enum))
        .collect();
    let named = variants.iter().filter(|v| has_word(source, v)).count();
    let mut exported = BTreeSet::new();
    for (i, _) in source.match_indices("pub use ") {
        let item = &source[i..];
        let item = &item[..item.find(';').unwrap_or(item.len())];
        exported.extend(words_in(item, c.rust_types));
    }
    for line in source.lines().filter(|l| l.contains("add_class::<")) {
        exported.extend(words_in(line, c.rust_types));
    }
    named >= 2 || exported.len() >= 2
}

/// Whether a Python source dispatches over the concept's kinds.
fn python_dispatches(source: &str, c: &Concept) -> bool {
    let mut named = BTreeSet::new();
    for line in source.lines() {
        let bare = line.trim().trim_end_matches(',').trim_matches('"');
        let keyed = c
            .python_classes
            .iter()
            .any(|k| line.contains(&format!("baornn.{k}:")));
        if line.contains("isinstance(")
            || line.starts_with("class ")
            || c.python_classes.contains(&bare)
            || keyed
        {
            named.extend(words_in(line, c.python_classes));
        }
    }
    named.len() >= 2
}

/// Every file under `dir` whose name ends with one of `extensions`, relative to `root`.
fn files(root: &Path, dir: &Path, extensions: &[&str], out: &mut Vec<String>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files(root, &path, extensions, out);
        } else if extensions
            .iter()
            .any(|e| path.to_string_lossy().ends_with(e))
        {
            let relative = path.strip_prefix(root).unwrap_or(&path);
            out.push(relative.to_string_lossy().replace('\\', "/"));
        }
    }
}

/// The files of the workspace that dispatch over the concept's kinds.
fn dispatching(root: &Path, c: &Concept) -> BTreeSet<String> {
    let mut rust = Vec::new();
    for krate in fs::read_dir(root.join("crates")).unwrap().flatten() {
        files(root, &krate.path().join("src"), &[".rs"], &mut rust);
    }
    let mut python = Vec::new();
    files(
        root,
        &root.join("python/baornn"),
        &[".py", ".pyi"],
        &mut python,
    );
    let read = |f: &String| fs::read_to_string(root.join(f)).unwrap();
    rust.iter()
        .filter(|f| rust_dispatches(&read(f), c))
        .chain(python.iter().filter(|f| python_dispatches(&read(f), c)))
        .cloned()
        .collect()
}

/// A row of a doc table: the backquoted paths of its first cell and whether it is marked
/// optional.
struct Row {
    paths: Vec<String>,
    optional: bool,
}

/// The rows of the table under the `## {heading}` section of `doc`.
fn table(doc: &str, heading: &str) -> Vec<Row> {
    let start = doc
        .find(&format!("\n## {heading}\n"))
        .unwrap_or_else(|| panic!("docs/extending.md has no section \"{heading}\""));
    let section = &doc[start + 1..];
    let end = section[3..].find("\n## ").map_or(section.len(), |e| e + 3);
    section[..end]
        .lines()
        .filter(|l| l.starts_with('|') && !l.starts_with("|---") && !l.starts_with("| file"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').collect();
            let paths = cells[1]
                .split('`')
                .skip(1)
                .step_by(2)
                .map(str::to_owned)
                .collect();
            let optional = cells.get(2).is_some_and(|c| c.contains("optional"));
            Row { paths, optional }
        })
        .collect()
}

/// What is wrong with the section of `doc` for `c` against the sources under `root`.
fn problems(root: &Path, doc: &str, c: &Concept) -> Vec<String> {
    let rows = table(doc, c.heading);
    let listed: BTreeSet<String> = rows
        .iter()
        .flat_map(|r| r.paths.iter().cloned())
        .filter(|p| !p.contains('<'))
        .collect();
    let dispatching = dispatching(root, c);
    let mut problems = Vec::new();
    for f in dispatching.difference(&listed) {
        problems.push(format!("{f} dispatches over the kinds but is not listed"));
    }
    for row in &rows {
        for p in row.paths.iter().filter(|p| !p.contains('<')) {
            if !root.join(p).is_file() {
                problems.push(format!("{p} is listed but does not exist"));
            } else if !row.optional && !dispatching.contains(p) {
                problems.push(format!(
                    "{p} is listed but does not dispatch over the kinds (nor is it marked optional)"
                ));
            }
        }
    }
    problems
}

#[test]
fn the_extension_tables_list_the_files_that_dispatch_over_the_kinds() {
    let Some(root) = workspace() else {
        println!("not in the workspace: no docs to check");
        return;
    };
    let doc = fs::read_to_string(root.join("docs/extending.md")).unwrap();
    for c in [&OBSTACLE, &BASE] {
        let problems = problems(&root, &doc, c);
        assert!(
            problems.is_empty(),
            "docs/extending.md, \"{}\":\n  {}",
            c.heading,
            problems.join("\n  ")
        );
    }
}

/// `doc` without the row of `file` in the `## {heading}` section.
fn without_row(doc: &str, heading: &str, file: &str) -> String {
    let start = doc.find(&format!("\n## {heading}\n")).unwrap();
    let (before, section) = doc.split_at(start);
    let row = section
        .lines()
        .find(|l| l.starts_with(&format!("| `{file}`")))
        .unwrap_or_else(|| panic!("no row for {file} under \"{heading}\""));
    format!("{before}{}", section.replacen(&format!("{row}\n"), "", 1))
}

#[test]
fn the_check_fails_on_a_missing_or_a_stale_row() {
    let Some(root) = workspace() else {
        return;
    };
    let doc = fs::read_to_string(root.join("docs/extending.md")).unwrap();
    for (c, file) in [
        (&OBSTACLE, "crates/mm-kinematics/src/collision/broad.rs"),
        (&OBSTACLE, "python/baornn/sim/obstacles.py"),
        (&BASE, "crates/baornn-core/src/problem.rs"),
        (&BASE, "crates/baornn-py/src/lib.rs"),
    ] {
        let problems = problems(&root, &without_row(&doc, c.heading, file), c);
        assert!(
            problems.iter().any(|p| p.starts_with(file)),
            "dropping {file} from \"{}\" went unnoticed",
            c.heading
        );
    }
    // A file that does not dispatch over the kinds, listed as if it did.
    let stale = doc.replacen(
        "| `crates/mm-kinematics/src/collision/mod.rs` |",
        "| `crates/mm-kinematics/src/collision/chain.rs` |",
        1,
    );
    let problems = problems(&root, &stale, &OBSTACLE);
    assert!(
        problems
            .iter()
            .any(|p| p.starts_with("crates/mm-kinematics/src/collision/chain.rs")),
        "a stale row went unnoticed: {problems:?}"
    );
}
