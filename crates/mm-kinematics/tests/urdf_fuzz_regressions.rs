//! Every input in `tests/data/fuzz_regressions/` loads or gives a typed `UrdfError` with both
//! readers, driven as the fuzz target `fuzz/fuzz_targets/urdf_load.rs` drives them.
#![cfg(feature = "urdf")]

#[path = "data/paths.rs"]
mod paths;

use mm_kinematics::{BaseKind, BaseOptions, UrdfChain, UrdfRobot};

const CHAINS: [(&str, &str); 6] = [
    ("base", "iiwa_link_ee"),
    ("base_link", "tool0"),
    ("lbr_iiwa_link_0", "lbr_iiwa_link_7"),
    ("base_footprint", "arm_tool_link"),
    ("base_footprint", "arm_right_tool_link"),
    ("base_link", "imu_link"),
];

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
        let Ok(xml) = std::fs::read_to_string(file) else {
            continue; // The fuzz target skips non-UTF-8 input too.
        };
        let name = file.file_name().unwrap().to_string_lossy();
        for (base, tip) in CHAINS {
            if let Err(e) = UrdfChain::<16>::from_str(&xml, base, tip) {
                assert!(!e.to_string().is_empty(), "{name}");
            }
        }
        for kind in [
            BaseKind::Auto,
            BaseKind::Fixed,
            BaseKind::DiffDrive,
            BaseKind::Omni,
        ] {
            let options = BaseOptions {
                kind,
                ..BaseOptions::default()
            };
            for (_, tip) in CHAINS {
                match UrdfRobot::<16>::from_str(&xml, tip, None, &options) {
                    Ok(robot) => {
                        for i in 0..robot.links.len() {
                            let pose = robot.link_pose(i, &[0.0; 16]);
                            assert!(
                                pose.translation.iter().all(|v| v.is_finite()),
                                "{name}: link {} at {:?}",
                                robot.links[i].name,
                                pose.translation
                            );
                        }
                    }
                    Err(e) => assert!(!e.to_string().is_empty(), "{name}"),
                }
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
