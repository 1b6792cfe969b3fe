//! Paths of the test data kept in this crate (`tests/data/`): real robot descriptions with
//! their licences in `urdf/`, pinocchio's reference numbers in `reference/`. Included by the
//! tests that need them with `#[path]`; nothing here looks outside the crate.
#![allow(dead_code)]

use std::path::PathBuf;

/// `tests/data/<sub>` of this crate.
pub fn data(sub: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(sub)
}

/// A robot description in `tests/data/urdf/`.
pub fn urdf(file: &str) -> PathBuf {
    data("urdf").join(file)
}

/// A file of reference numbers in `tests/data/reference/`.
pub fn reference(file: &str) -> PathBuf {
    data("reference").join(file)
}
