//! Any bytes given to the URDF loader load or give a typed `UrdfError`: never a panic, a hang
//! or unbounded memory (libFuzzer's `-timeout` and `-rss_limit_mb` catch the last two). Both
//! readers are driven: `UrdfChain` (base and tip) and `UrdfRobot` (tip, base kind, options).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mm_kinematics::{BaseDescription, BaseKind, BaseOptions, UrdfChain, UrdfRobot};

/// (base, tip) pairs of the seed files, so that mutations of a real file reach chain
/// building rather than stopping at an unknown link.
const CHAINS: [(&str, &str); 6] = [
    ("base", "iiwa_link_ee"),
    ("base_link", "tool0"),
    ("lbr_iiwa_link_0", "lbr_iiwa_link_7"),
    ("base_footprint", "arm_tool_link"),
    ("base_footprint", "arm_right_tool_link"),
    ("base_link", "imu_link"),
];

const KINDS: [BaseKind; 4] = [
    BaseKind::Auto,
    BaseKind::Fixed,
    BaseKind::DiffDrive,
    BaseKind::Omni,
];

fn finite_positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    for (base, tip) in CHAINS {
        match UrdfChain::<16>::from_str(xml, base, tip) {
            Ok(arm) => {
                assert_eq!(arm.joint_names.len(), arm.chain.dof());
                let p = arm.chain.tip_position(&[0.0; 16]);
                assert!(p.iter().all(|v| v.is_finite()), "non-finite tip {p:?}");
            }
            // The message must be printable too.
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }

    // One base kind per input (chosen by its length, so mutations visit all of them), with
    // or without overrides, to keep the executions per second up.
    let kind = KINDS[data.len() % KINDS.len()];
    let given = data.len() % 8 >= 4;
    let options = BaseOptions {
        kind,
        wheel_radius: given.then_some(0.1),
        half_track: given.then_some(0.25),
        offset: given.then_some(0.0),
        max_wheel_speed: given.then_some(10.0),
        max_body_velocity: given.then_some([1.0, 1.0, 1.0]),
    };
    for (_, tip) in CHAINS {
        match UrdfRobot::<16>::from_str(xml, tip, None, &options) {
            Ok(robot) => {
                assert_eq!(robot.joint_names.len(), robot.chain.dof());
                assert_eq!(robot.links[0].name, robot.base_link);
                let q = [0.0; 16];
                for i in 0..robot.links.len() {
                    let pose = robot.link_pose(i, &q);
                    assert!(pose.translation.iter().all(|v| v.is_finite()));
                }
                assert!(robot.collisions.iter().all(|c| c.link < robot.links.len()));
                assert_eq!(robot.link(tip).map(|i| &robot.links[i].name), Some(&robot.tip_link));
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
                        }
                    }
                }
            }
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
