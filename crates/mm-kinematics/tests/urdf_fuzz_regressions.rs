//! Every input in `tests/data/fuzz_regressions/` loads or gives a typed `UrdfError` with both
//! readers, driven as the fuzz target `fuzz/fuzz_targets/urdf_load.rs` drives them.
#![cfg(feature = "urdf")]

#[path = "data/paths.rs"]
mod paths;

#[path = "data/fuzz_drive.rs"]
mod drive;

use mm_kinematics::{BaseKind, BaseOptions, UrdfRobot};

#[test]
fn regression_inputs_load_or_give_typed_errors() {
    let dir = paths::data("fuzz_regressions");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "md"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 4,
        "{} inputs in {}",
        files.len(),
        dir.display()
    );
    for file in &files {
        // The fuzz target skips input that is not UTF-8 too.
        let Ok(xml) = std::fs::read_to_string(file) else {
            continue;
        };
        // Every kind with and without overrides, not only the one the fuzz target chose.
        for kind in drive::KINDS {
            for given in [false, true] {
                let outcome = std::panic::catch_unwind(|| {
                    drive::exercise(&xml, &drive::options(kind, given))
                });
                assert!(
                    outcome.is_ok(),
                    "{} ({kind:?}, overrides {given})",
                    file.display()
                );
            }
        }
    }
}

#[test]
fn the_probes_give_the_errors_they_were_written_for() {
    let load = |file: &str, kind| {
        let xml = std::fs::read_to_string(paths::data("fuzz_regressions").join(file)).unwrap();
        UrdfRobot::<16>::from_str(
            &xml,
            "arm_tool_link",
            None,
            &BaseOptions {
                kind,
                ..BaseOptions::default()
            },
        )
    };
    let e = load("overflow_fixed_offshoot.urdf", BaseKind::Auto).unwrap_err();
    assert!(e.to_string().contains("joint \"fb\""), "{e}");
    assert!(e.to_string().contains("not finite"), "{e}");
    let robot = load("overflow_mecanum_layout.urdf", BaseKind::Omni).unwrap();
    match robot.base {
        mm_kinematics::BaseDescription::Omni(o) => {
            let m = o.mecanum.unwrap();
            assert_eq!((m.half_length, m.half_width), (1.7e308, 1.7e308));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        load("zero_axis_wheel.urdf", BaseKind::Auto).unwrap().base,
        mm_kinematics::BaseDescription::Fixed
    );
}
