//! What the URDF reader accepts and what it makes of it: hand-computed kinematics of a tiny
//! robot, the URDF defaults, version-dependent attributes, elements that look like joints but
//! are not, and robustness against arbitrarily damaged input.
#![cfg(feature = "urdf")]

#[path = "data/paths.rs"]
mod paths;

use core::f64::consts::FRAC_PI_2;

use mm_kinematics::{JointKind, SerialChain, UrdfChain};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn robot(version: Option<&str>, body: &str) -> String {
    let version = version.map_or(String::new(), |v| format!(" version=\"{v}\""));
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\"{version}>\n{body}\n</robot>\n")
}

fn links(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("<link name=\"{n}\"/>\n"))
        .collect()
}

fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
    (a - Vector3::from(b)).norm() < 1e-12
}

/// base -j1 revolute z-> l1 -j2 prismatic-> l2 -j3 fixed-> tip. j2's frame is pitched by
/// +90 degrees, so its x axis points along the base's -z.
const TINY: &str = r#"<robot name="tiny">
  <link name="base"/> <link name="l1"/> <link name="l2"/> <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/> <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/> <child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/> <axis xyz="2 0 0"/>
    <limit lower="0" upper="0.5" effort="10" velocity="0.3"/>
  </joint>
  <joint name="j3" type="fixed">
    <parent link="l2"/> <child link="tip"/> <origin xyz="0 0 0.05"/>
  </joint>
</robot>"#;

#[test]
fn tiny_robot_kinematics_by_hand() {
    let arm = UrdfChain::<4>::from_str(TINY, "base", "tip").unwrap();
    assert_eq!(arm.robot_name, "tiny");
    assert_eq!(arm.joint_names, ["j1", "j2"]);
    let j = arm.chain.joints();
    assert_eq!(
        (j[0].kind, j[1].kind),
        (JointKind::Revolute, JointKind::Prismatic)
    );
    assert_eq!(
        (j[0].lower, j[0].upper, j[0].max_velocity),
        (-1.0, 1.0, 2.0)
    );
    assert_eq!((j[1].lower, j[1].upper, j[1].max_velocity), (0.0, 0.5, 0.3));
    // The axis "2 0 0" is normalised.
    assert!(close(j[1].axis, [1.0, 0.0, 0.0]));

    // Zero: 0.1 up, 0.2 along x, then the fixed 0.05 along j2's z, which is the base's +x.
    let c = &arm.chain;
    assert!(close(c.tip_position(&[0.0; 4]), [0.25, 0.0, 0.1]));
    // The slide moves along j2's x = the base's -z.
    assert!(close(
        c.tip_position(&[0.0, 0.3, 0.0, 0.0]),
        [0.25, 0.0, -0.2]
    ));
    // Turning j1 by +90 degrees about z takes +x to +y.
    assert!(close(
        c.tip_position(&[FRAC_PI_2, 0.3, 0.0, 0.0]),
        [0.0, 0.25, -0.2]
    ));
    let pose = c.tip_pose(&[FRAC_PI_2, 0.3, 0.0, 0.0]);
    assert!(close(pose.translation.vector, [0.0, 0.25, -0.2]));
    // Tip z (= j2's z, the base's +x at zero) is turned to +y.
    assert!(close(pose.rotation * Vector3::z(), [0.0, 1.0, 0.0]));
}

#[test]
fn serial_chain_convenience_constructors() {
    let from_str: SerialChain<4> = SerialChain::from_urdf_str(TINY, "base", "tip").unwrap();
    assert_eq!(
        from_str,
        UrdfChain::<4>::from_str(TINY, "base", "tip").unwrap().chain
    );
    let file = paths::urdf("iiwa14_pybullet.urdf");
    let chain = SerialChain::<7>::from_urdf_file(&file, "lbr_iiwa_link_0", "lbr_iiwa_link_7");
    assert_eq!(chain.unwrap().dof(), 7);
}

#[test]
fn sub_chains_start_and_end_anywhere() {
    // base -> l2 ends right after the slide: no tip offset.
    let arm = UrdfChain::<4>::from_str(TINY, "base", "l2").unwrap();
    assert_eq!(arm.joint_names, ["j1", "j2"]);
    assert!(close(arm.chain.tip_position(&[0.0; 4]), [0.2, 0.0, 0.1]));
    // l1 -> tip is the slide alone, in l1's frame.
    let arm = UrdfChain::<4>::from_str(TINY, "l1", "tip").unwrap();
    assert_eq!(arm.joint_names, ["j2"]);
    assert!(close(
        arm.chain.tip_position(&[0.1, 0.0, 0.0, 0.0]),
        [0.25, 0.0, -0.1]
    ));
}

#[test]
fn urdf_defaults_origin_axis_and_continuous_limits() {
    // No <origin>: identity. No <axis>: x. Continuous without <limit>: unlimited.
    let body = links(&["a", "b", "c"])
        + r#"<joint name="c1" type="continuous"><parent link="a"/><child link="b"/></joint>
<joint name="f" type="fixed"><parent link="b"/><child link="c"/><origin xyz="0 1 0"/></joint>"#;
    let arm = UrdfChain::<2>::from_str(&robot(None, &body), "a", "c").unwrap();
    let j = arm.chain.joints()[0];
    assert_eq!(j.kind, JointKind::Continuous);
    assert!(close(j.axis, [1.0, 0.0, 0.0]));
    assert_eq!(
        (j.lower, j.upper, j.max_velocity),
        (f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
    );
    // About x, +90 degrees takes the y offset to +z.
    assert!(close(
        arm.chain.tip_position(&[FRAC_PI_2, 0.0]),
        [0.0, 0.0, 1.0]
    ));

    // A continuous joint's <limit> gives its velocity; its lower/upper are meaningless.
    let body = body.replace(
        "<child link=\"b\"/>",
        "<child link=\"b\"/><limit effort=\"1\" velocity=\"4\"/>",
    );
    let arm = UrdfChain::<2>::from_str(&robot(None, &body), "a", "c").unwrap();
    let j = arm.chain.joints()[0];
    assert_eq!(
        (j.lower, j.upper, j.max_velocity),
        (f64::NEG_INFINITY, f64::INFINITY, 4.0)
    );
}

#[test]
fn urdf_1_2_velocity_is_optional() {
    let body = links(&["a", "b"])
        + r#"<joint name="r" type="revolute"><parent link="a"/><child link="b"/>
<limit lower="-1" upper="2"/></joint>"#;
    let arm = UrdfChain::<1>::from_str(&robot(Some("1.2"), &body), "a", "b").unwrap();
    let j = arm.chain.joints()[0];
    assert_eq!(
        (j.lower, j.upper, j.max_velocity),
        (-1.0, 2.0, f64::INFINITY)
    );
    // Before 1.2 the same file lacks a required attribute.
    assert!(UrdfChain::<1>::from_str(&robot(None, &body), "a", "b").is_err());
}

#[test]
fn quaternion_origins_from_urdf_1_1() {
    // A quarter turn about z, once as rpy and once as quat_xyzw (x y z w).
    let h = core::f64::consts::FRAC_1_SQRT_2;
    let make = |version: Option<&str>, origin: &str| {
        let body = links(&["a", "b", "c"])
            + &format!(
                r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/>{origin}</joint>
<joint name="p" type="prismatic"><parent link="b"/><child link="c"/>
<limit lower="0" upper="1" velocity="1"/></joint>"#
            );
        UrdfChain::<1>::from_str(&robot(version, &body), "a", "c").unwrap()
    };
    let rpy = make(None, r#"<origin rpy="0 0 1.5707963267948966"/>"#);
    let quat = make(
        Some("1.1"),
        &format!(r#"<origin quat_xyzw="0 0 {h} {h}"/>"#),
    );
    // The slide along x moves along the base's +y once turned.
    for arm in [&rpy, &quat] {
        assert!(close(arm.chain.tip_position(&[0.5]), [0.0, 0.5, 0.0]));
    }
    // Before 1.1 quat_xyzw is not an attribute of <origin>; urdfdom and urdf-rs ignore it.
    let old = make(None, &format!(r#"<origin quat_xyzw="0 0 {h} {h}"/>"#));
    assert!(close(old.chain.tip_position(&[0.5]), [0.5, 0.0, 0.0]));
}

#[test]
fn only_top_level_joints_are_kinematic() {
    // A <joint> in a <transmission> or <gazebo> block and a namespaced <drake:joint> are not
    // joints of the tree; read as such they would clash with "j" or add a second parent.
    let body = links(&["a", "b"])
        + r#"<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
<transmission name="t"><type>SimpleTransmission</type>
  <joint name="j"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
</transmission>
<gazebo reference="j"><joint name="j" type="fixed"><parent link="b"/><child link="a"/></joint></gazebo>
<drake:joint xmlns:drake="http://drake.mit.edu" name="d" type="planar">
  <parent link="b"/><child link="a"/>
</drake:joint>"#;
    let arm = UrdfChain::<1>::from_str(&robot(None, &body), "a", "b").unwrap();
    assert_eq!(arm.joint_names, ["j"]);
}

#[test]
fn entities_in_names_are_resolved() {
    let body = links(&["a&amp;b", "c"])
        + r#"<joint name="j&lt;1&gt;" type="continuous"><parent link="a&amp;b"/><child link="c"/></joint>"#;
    let arm = UrdfChain::<1>::from_str(&robot(None, &body), "a&b", "c").unwrap();
    assert_eq!(arm.joint_names, ["j<1>"]);
    assert_eq!(arm.base_link, "a&b");
}

#[test]
fn windows_line_endings_keep_line_numbers() {
    let xml = TINY
        .replace('\n', "\r\n")
        .replace("xyz=\"0.2 0 0\"", "xyz=\"0.2 0 zero\"");
    let e = UrdfChain::<4>::from_str(&xml, "base", "tip").unwrap_err();
    assert!(e.to_string().starts_with("line 10: joint \"j2\""), "{e}");
}

#[test]
fn damaged_files_give_errors_not_panics() {
    let text = std::fs::read_to_string(paths::urdf("iiwa14_drake.urdf")).unwrap();
    let parse = |xml: &str| UrdfChain::<8>::from_str(xml, "base", "iiwa_link_ee");
    assert!(parse(&text).is_ok());

    // Every truncation on a char boundary, in steps: never a panic, and never a chain, since
    // the root is not closed.
    let mut cuts = 0;
    for cut in (0..text.len()).step_by(13) {
        if text.is_char_boundary(cut) {
            let e = parse(&text[..cut]).expect_err("a truncated file was accepted");
            assert!(!e.to_string().is_empty());
            cuts += 1;
        }
    }
    assert!(cuts > 1000);

    // Seeded single-byte damage: any outcome but a panic is fine; a file still accepted must
    // still have the seven joints in order.
    let noise = b"<>/\"'= &;$({x0.-9e\n";
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2024);
    let mut accepted = 0;
    for _ in 0..2000 {
        let mut bytes = text.clone().into_bytes();
        let at = rng.random_range(0..bytes.len());
        bytes[at] = noise[rng.random_range(0..noise.len())];
        let Ok(xml) = String::from_utf8(bytes) else {
            continue;
        };
        if let Ok(arm) = parse(&xml) {
            assert_eq!(arm.chain.dof(), 7);
            accepted += 1;
        }
    }
    // Most damage falls in comments, meshes or inertia, which the chain does not use.
    assert!(accepted > 0);
}
