//! Any bytes given to the URDF loader load or give a typed `UrdfError`: never a panic, a hang
//! or unbounded memory (libFuzzer's `-timeout` and `-rss_limit_mb` catch the last two). Both
//! readers are driven, `UrdfChain` (base and tip) and `UrdfRobot` (tip, base kind, options),
//! by the code the regression test `tests/urdf_fuzz_regressions.rs` of mm-kinematics runs.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/mm-kinematics/tests/data/fuzz_drive.rs"]
mod drive;

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    // One base kind per input, with or without overrides, chosen by its length so that
    // mutations visit all of them while each input costs one pass per tip.
    let kind = drive::KINDS[data.len() % drive::KINDS.len()];
    drive::exercise(xml, &drive::options(kind, data.len() % 8 >= 4));
});
