//! What the fuzz target (`fuzz/fuzz_targets/urdf_load.rs`) does with one input, shared with
//! the regression test `tests/urdf_fuzz_regressions.rs` so that both check the same things:
//! both readers load the input or give a typed error with a message; what loads is sane.
#![allow(dead_code)]

use mm_kinematics::{BaseDescription, BaseKind, BaseOptions, UrdfChain, UrdfRobot};

/// (base, tip) pairs of the seed files, so that mutations of a real file reach chain
/// building rather than stopping at an unknown link.
pub const CHAINS: [(&str, &str); 6] = [
    ("base", "iiwa_link_ee"),
    ("base_link", "tool0"),
    ("lbr_iiwa_link_0", "lbr_iiwa_link_7"),
    ("base_footprint", "arm_tool_link"),
    ("base_footprint", "arm_right_tool_link"),
    ("base_link", "imu_link"),
];

/// Every base kind.
pub const KINDS: [BaseKind; 4] = [
    BaseKind::Auto,
    BaseKind::Fixed,
    BaseKind::DiffDrive,
    BaseKind::Omni,
];

/// Base options: `kind`, and every override set when `given`.
pub fn options(kind: BaseKind, given: bool) -> BaseOptions {
    BaseOptions {
        kind,
        wheel_radius: given.then_some(0.1),
        half_track: given.then_some(0.25),
        offset: given.then_some(0.0),
        max_wheel_speed: given.then_some(10.0),
        max_body_velocity: given.then_some([1.0, 1.0, 1.0]),
    }
}

fn finite_positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Loads `xml` with `UrdfChain` for every pair of [`CHAINS`] and with `UrdfRobot` for every
/// tip under `options`; panics on anything but a sane robot or a printable error.
pub fn exercise(xml: &str, options: &BaseOptions) {
    for (base, tip) in CHAINS {
        match UrdfChain::<16>::from_str(xml, base, tip) {
            Ok(arm) => {
                assert_eq!(arm.joint_names.len(), arm.chain.dof());
                let p = arm.chain.tip_position(&[0.0; 16]);
                assert!(p.iter().all(|v| v.is_finite()), "non-finite tip {p:?}");
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    for (_, tip) in CHAINS {
        match UrdfRobot::<16>::from_str(xml, tip, None, options) {
            Ok(robot) => check_robot(&robot, tip),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
}

fn check_robot(robot: &UrdfRobot<16>, tip: &str) {
    assert_eq!(robot.joint_names.len(), robot.chain.dof());
    assert_eq!(robot.links[0].name, robot.base_link);
    for i in 0..robot.links.len() {
        let pose = robot
            .link_pose(i, &[0.0; 16])
            .expect("a pose for every link");
        assert!(
            pose.translation.iter().all(|v| v.is_finite()),
            "link {} at {:?}",
            robot.links[i].name,
            pose.translation
        );
    }
    assert_eq!(robot.link_pose(robot.links.len(), &[0.0; 16]), None);
    assert!(robot.collisions.iter().all(|c| c.link < robot.links.len()));
    assert_eq!(
        robot.link(tip).map(|i| &robot.links[i].name),
        Some(&robot.tip_link)
    );
    match &robot.base {
        BaseDescription::Fixed => {}
        BaseDescription::DiffDrive(d) => {
            assert!(finite_positive(d.wheel_radius), "{d:?}");
            assert!(finite_positive(d.half_track), "{d:?}");
            assert!(finite_positive(d.max_wheel_speed), "{d:?}");
            assert!(d.offset.is_finite(), "{d:?}");
        }
        BaseDescription::Omni(o) => {
            assert!(o.max_body_velocity.is_some() || o.mecanum.is_some());
            if let Some(m) = &o.mecanum {
                assert!(finite_positive(m.wheel_radius), "{m:?}");
                assert!(finite_positive(m.half_length), "{m:?}");
                assert!(finite_positive(m.half_width), "{m:?}");
                assert!(finite_positive(m.max_wheel_speed), "{m:?}");
                assert!(m.offset.is_finite(), "{m:?}");
            }
        }
    }
}
