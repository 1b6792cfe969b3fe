//! Every kind of bad URDF input gives its own typed error naming the culprit, never a panic
//! and never a silently wrong chain. Bad inputs are small edits of a tiny inline robot or of
//! the real Drake iiwa14 file.
#![cfg(feature = "urdf")]

#[path = "data/paths.rs"]
mod paths;

use std::path::PathBuf;

use mm_kinematics::urdf::LinkRole;
use mm_kinematics::{UrdfChain, UrdfError, UrdfErrorKind};

/// base -j1(revolute)-> l1 -j2(prismatic)-> l2 -j3(fixed)-> tip, and base -js-> side.
const TINY: &str = r#"<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="tip"/>
  <link name="side"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="10" velocity="0.3"/>
  </joint>
  <joint name="j3" type="fixed">
    <parent link="l2"/>
    <child link="tip"/>
    <origin xyz="0 0 0.05"/>
  </joint>
  <joint name="js" type="revolute">
    <parent link="base"/>
    <child link="side"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
</robot>
"#;

/// `src` with the single occurrence of `from` replaced; panics if `from` is not there exactly
/// once, so that no test passes on an edit that did not happen.
fn edit(src: &str, from: &str, to: &str) -> String {
    assert_eq!(
        src.matches(from).count(),
        1,
        "edit target {from:?} must occur once"
    );
    src.replacen(from, to, 1)
}

/// 1-based line of the single occurrence of `needle`.
fn line_of(src: &str, needle: &str) -> usize {
    assert_eq!(src.matches(needle).count(), 1, "{needle:?} must occur once");
    let at = src.find(needle).unwrap();
    src[..at].matches('\n').count() + 1
}

fn fail(xml: &str, base: &str, tip: &str) -> UrdfError {
    match UrdfChain::<8>::from_str(xml, base, tip) {
        Ok(c) => panic!("accepted a bad URDF as joints {:?}", c.joint_names),
        Err(e) => e,
    }
}

fn fail_tiny(xml: &str) -> UrdfError {
    fail(xml, "base", "tip")
}

/// Asserts that the message contains every one of `parts`.
fn says(e: &UrdfError, parts: &[&str]) {
    let msg = e.to_string();
    for part in parts {
        assert!(
            msg.contains(part),
            "message {msg:?} does not mention {part:?}"
        );
    }
}

fn drake_iiwa() -> (PathBuf, String) {
    let path = paths::urdf("iiwa14_drake.urdf");
    let text = std::fs::read_to_string(&path).expect("drake iiwa14 file is readable");
    (path, text)
}

#[test]
fn tiny_robot_itself_is_fine() {
    // The baseline every edit below starts from must parse, or the tests prove nothing.
    let c = UrdfChain::<8>::from_str(TINY, "base", "tip").unwrap();
    assert_eq!(c.joint_names, ["j1", "j2"]);
}

// --- XML --------------------------------------------------------------------------------

#[test]
fn malformed_xml_mismatched_end_tag() {
    let xml = edit(
        TINY,
        "<origin xyz=\"0 0 0.05\"/>\n  </joint>",
        "<origin xyz=\"0 0 0.05\"/>\n  </jiont>",
    );
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MalformedXml { line, .. } => assert_eq!(*line, line_of(&xml, "</jiont>")),
        other => panic!("{other:?}"),
    }
    says(&e, &["malformed XML", "jiont"]);
}

#[test]
fn malformed_xml_unquoted_attribute() {
    let xml = edit(TINY, "<axis xyz=\"0 1 0\"/>", "<axis xyz=0 1 0/>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MalformedXml { line, .. } => {
            assert_eq!(*line, line_of(&xml, "<axis xyz=0 1 0/>"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn malformed_xml_truncated_file() {
    let cut = &TINY[..TINY.find("<joint name=\"js\"").unwrap()];
    let e = fail_tiny(cut);
    match e.kind() {
        UrdfErrorKind::MalformedXml { line, message } => {
            assert_eq!(*line, line_of(TINY, "<robot name"));
            assert!(message.contains("<robot>"), "{message}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn malformed_xml_unknown_entity() {
    let xml = edit(TINY, "<link name=\"side\"/>", "<link name=\"side&nbsp;\"/>");
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MalformedXml { line, .. } => {
            assert_eq!(*line, line_of(&xml, "side&nbsp;"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn root_element_must_be_robot() {
    let xml = edit(TINY, "<robot name=\"tiny\">", "<robut name=\"tiny\">");
    let xml = edit(&xml, "</robot>", "</robut>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::NotARobot { root, line } => {
            assert_eq!(root, "robut");
            assert_eq!(*line, 2);
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["<robut>"]);
}

// --- links and the path -----------------------------------------------------------------

#[test]
fn unknown_base_link() {
    let e = fail(TINY, "bsae", "tip");
    match e.kind() {
        UrdfErrorKind::UnknownLink { role, link } => {
            assert_eq!(*role, LinkRole::Base);
            assert_eq!(link, "bsae");
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["base link \"bsae\""]);
}

#[test]
fn unknown_tip_link() {
    let e = fail(TINY, "base", "tool0");
    match e.kind() {
        UrdfErrorKind::UnknownLink { role, link } => {
            assert_eq!(*role, LinkRole::Tip);
            assert_eq!(link, "tool0");
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["tip link \"tool0\""]);
}

#[test]
fn no_path_when_tip_is_an_ancestor_of_base() {
    let e = fail(TINY, "l2", "base");
    match e.kind() {
        UrdfErrorKind::NoPath { base, tip } => {
            assert_eq!((base.as_str(), tip.as_str()), ("l2", "base"))
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"l2\"", "\"base\""]);
}

#[test]
fn no_path_to_a_sibling_branch() {
    let e = fail(TINY, "side", "tip");
    match e.kind() {
        UrdfErrorKind::NoPath { base, tip } => {
            assert_eq!((base.as_str(), tip.as_str()), ("side", "tip"))
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"side\"", "\"tip\""]);
}

#[test]
fn no_movable_joint_between_base_and_tip() {
    for (base, tip) in [("l2", "tip"), ("tip", "tip")] {
        match fail(TINY, base, tip).kind() {
            UrdfErrorKind::NoMovableJoints { base: b, tip: t } => {
                assert_eq!((b.as_str(), t.as_str()), (base, tip))
            }
            other => panic!("{base} -> {tip}: {other:?}"),
        }
    }
}

#[test]
fn joint_naming_an_undeclared_link() {
    let xml = edit(TINY, "<child link=\"side\"/>", "<child link=\"sdie\"/>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::UndeclaredLink {
            joint,
            role,
            link,
            line,
        } => {
            assert_eq!(
                (joint.as_str(), role.as_str(), link.as_str()),
                ("js", "child", "sdie")
            );
            assert_eq!(*line, line_of(&xml, "<joint name=\"js\""));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"js\"", "\"sdie\""]);
}

#[test]
fn link_with_two_parents() {
    let xml = edit(TINY, "<child link=\"side\"/>", "<child link=\"l1\"/>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MultipleParents {
            link,
            first,
            second,
        } => {
            assert_eq!(
                (link.as_str(), first.as_str(), second.as_str()),
                ("l1", "j1", "js")
            )
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"l1\"", "\"j1\"", "\"js\""]);
}

#[test]
fn joints_forming_a_loop() {
    // j1: side -> l1 and js: l1 -> side, so walking up from the tip never reaches base.
    let xml = edit(
        TINY,
        "<parent link=\"base\"/>\n    <child link=\"l1\"/>",
        "<parent link=\"side\"/>\n    <child link=\"l1\"/>",
    );
    let xml = edit(
        &xml,
        "<parent link=\"base\"/>\n    <child link=\"side\"/>",
        "<parent link=\"l1\"/>\n    <child link=\"side\"/>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::KinematicLoop { link } => assert!(["l1", "side"].contains(&link.as_str())),
        other => panic!("{other:?}"),
    }
    // A joint whose parent is its own child is the smallest loop.
    let xml = edit(TINY, "<parent link=\"l2\"/>", "<parent link=\"tip\"/>");
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::KinematicLoop { link } => assert_eq!(link, "tip"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn duplicate_link_name() {
    let xml = edit(TINY, "<link name=\"side\"/>", "<link name=\"l1\"/>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::DuplicateName {
            element,
            name,
            line,
            first_line,
        } => {
            assert_eq!((element.as_str(), name.as_str()), ("link", "l1"));
            assert_eq!((*first_line, *line), (4, 7));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["<link>", "\"l1\"", "line 4"]);
}

#[test]
fn duplicate_joint_name() {
    let xml = edit(TINY, "<joint name=\"js\"", "<joint name=\"j1\"");
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::DuplicateName { element, name, .. } => {
            assert_eq!((element.as_str(), name.as_str()), ("joint", "j1"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn joint_without_parent_element() {
    let xml = edit(TINY, "    <parent link=\"l2\"/>\n", "");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MissingElement {
            joint,
            element,
            line,
        } => {
            assert_eq!((joint.as_str(), element.as_str()), ("j3", "parent"));
            assert_eq!(*line, line_of(&xml, "<joint name=\"j3\""));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"j3\"", "<parent>"]);
}

#[test]
fn joint_without_name_or_type() {
    let xml = edit(
        TINY,
        "<joint name=\"js\" type=\"revolute\">",
        "<joint type=\"revolute\">",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MissingAttribute {
            element,
            attribute,
            line,
        } => {
            assert_eq!((element.as_str(), attribute.as_str()), ("<joint>", "name"));
            assert_eq!(*line, line_of(&xml, "<joint type=\"revolute\">"));
        }
        other => panic!("{other:?}"),
    }
    let xml = edit(
        TINY,
        "<joint name=\"js\" type=\"revolute\">",
        "<joint name=\"js\">",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MissingAttribute {
            element, attribute, ..
        } => {
            assert!(element.contains("\"js\""), "{element}");
            assert_eq!(attribute, "type");
        }
        other => panic!("{other:?}"),
    }
}

// --- joint types ------------------------------------------------------------------------

fn unsupported(joint_type: &str) {
    let xml = edit(
        TINY,
        "<joint name=\"j2\" type=\"prismatic\">",
        &format!("<joint name=\"j2\" type=\"{joint_type}\">"),
    );
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::UnsupportedJoint {
            joint,
            joint_type: t,
            line,
        } => {
            assert_eq!((joint.as_str(), t.as_str()), ("j2", joint_type));
            assert_eq!(*line, line_of(&xml, "<joint name=\"j2\""));
        }
        other => panic!("{joint_type}: {other:?}"),
    }
    says(&e, &["\"j2\"", joint_type]);
    // The same joint off the chain is no concern of this chain.
    let off = edit(
        TINY,
        "<joint name=\"js\" type=\"revolute\">",
        &format!("<joint name=\"js\" type=\"{joint_type}\">"),
    );
    assert!(UrdfChain::<8>::from_str(&off, "base", "tip").is_ok());
}

#[test]
fn floating_joint_on_the_chain() {
    unsupported("floating");
}

#[test]
fn planar_joint_on_the_chain() {
    unsupported("planar");
}

#[test]
fn spherical_joint_on_the_chain() {
    unsupported("spherical");
}

#[test]
fn unknown_joint_type() {
    let xml = edit(TINY, "type=\"prismatic\"", "type=\"prismatc\"");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::InvalidJoint { joint, reason, .. } => {
            assert_eq!(joint, "j2");
            assert!(reason.contains("\"prismatc\""), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn mimic_joint_on_the_chain() {
    let xml = edit(TINY, "<limit lower=\"0\" upper=\"0.5\" effort=\"10\" velocity=\"0.3\"/>", "<limit lower=\"0\" upper=\"0.5\" effort=\"10\" velocity=\"0.3\"/>\n    <mimic joint=\"j1\" multiplier=\"0.1\"/>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MimicJoint {
            joint,
            mimics,
            line,
        } => {
            assert_eq!((joint.as_str(), mimics.as_str()), ("j2", "j1"));
            assert_eq!(*line, line_of(&xml, "<mimic"));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"j2\"", "\"j1\"", "mimic"]);
    // A mimic joint elsewhere in the tree does not matter to this chain.
    let off = edit(
        TINY,
        "<limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/>",
        "<limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/>\n    <mimic joint=\"j1\"/>",
    );
    assert!(UrdfChain::<8>::from_str(&off, "base", "tip").is_ok());
}

// --- limits -----------------------------------------------------------------------------

#[test]
fn revolute_without_limit_element() {
    let xml = edit(
        TINY,
        "    <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>\n",
        "",
    );
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MissingLimits {
            joint,
            joint_type,
            missing,
            line,
        } => {
            assert_eq!((joint.as_str(), joint_type.as_str()), ("j1", "revolute"));
            assert!(missing.contains("<limit>"), "{missing}");
            assert_eq!(*line, line_of(&xml, "<joint name=\"j1\""));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["revolute joint \"j1\"", "<limit>"]);
}

#[test]
fn revolute_limit_without_lower() {
    let xml = edit(
        TINY,
        "<limit lower=\"-1\" upper=\"1\"",
        "<limit upper=\"1\"",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MissingLimits {
            joint,
            missing,
            line,
            ..
        } => {
            assert_eq!(joint, "j1");
            assert!(missing.contains("lower"), "{missing}");
            assert_eq!(*line, line_of(&xml, "<limit upper=\"1\""));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn prismatic_without_limit_element() {
    let xml = edit(
        TINY,
        "    <limit lower=\"0\" upper=\"0.5\" effort=\"10\" velocity=\"0.3\"/>\n",
        "",
    );
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MissingLimits {
            joint, joint_type, ..
        } => {
            assert_eq!((joint.as_str(), joint_type.as_str()), ("j2", "prismatic"))
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["prismatic joint \"j2\""]);
}

#[test]
fn prismatic_limit_without_upper() {
    let xml = edit(TINY, "lower=\"0\" upper=\"0.5\"", "lower=\"0\"");
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MissingLimits { joint, missing, .. } => {
            assert_eq!(joint, "j2");
            assert!(missing.contains("upper"), "{missing}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn urdf_1_2_without_position_limits_still_needs_them() {
    // In URDF 1.2 an absent bound means "unlimited"; a revolute chain joint needs finite ones.
    let xml = edit(
        TINY,
        "<robot name=\"tiny\">",
        "<robot name=\"tiny\" version=\"1.2\">",
    );
    let xml = edit(
        &xml,
        "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>",
        "<limit velocity=\"2\"/>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MissingLimits { joint, .. } => assert_eq!(joint, "j1"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn limit_without_velocity_before_urdf_1_2() {
    let xml = edit(TINY, "effort=\"10\" velocity=\"2\"", "effort=\"10\"");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::MissingAttribute {
            element,
            attribute,
            line,
        } => {
            assert!(
                element.contains("<limit>") && element.contains("\"j1\""),
                "{element}"
            );
            assert_eq!(attribute, "velocity");
            assert_eq!(*line, line_of(&xml, "<limit lower=\"-1\""));
        }
        other => panic!("{other:?}"),
    }
    // Off the chain too: the file is invalid, and the message still names the joint.
    let xml = edit(TINY, "effort=\"1\" velocity=\"1\"", "effort=\"1\"");
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::MissingAttribute {
            element, attribute, ..
        } => {
            assert!(element.contains("\"js\""), "{element}");
            assert_eq!(attribute, "velocity");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn lower_limit_above_upper() {
    let xml = edit(
        TINY,
        "<limit lower=\"-1\" upper=\"1\"",
        "<limit lower=\"1\" upper=\"-1\"",
    );
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::InvalidJoint {
            joint,
            reason,
            line,
        } => {
            assert_eq!(joint, "j1");
            assert!(reason.contains("above"), "{reason}");
            assert_eq!(*line, line_of(&xml, "<limit lower=\"1\""));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"j1\""]);
}

#[test]
fn negative_velocity_limit() {
    let xml = edit(TINY, "velocity=\"0.3\"", "velocity=\"-0.3\"");
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::InvalidJoint { joint, reason, .. } => {
            assert_eq!(joint, "j2");
            assert!(reason.contains("negative"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

// --- numbers ----------------------------------------------------------------------------

/// Puts `value` into `attribute` of the element `element_prefix` (unique in TINY) and checks
/// the BadNumber error names joint, element, attribute, value and line.
fn bad_number(
    find: &str,
    replace: &str,
    joint: &str,
    element: &str,
    attribute: &str,
    value: &str,
    problem: &str,
) {
    let xml = edit(TINY, find, replace);
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::BadNumber {
            line,
            joint: j,
            element: el,
            attribute: at,
            value: v,
            problem: p,
        } => {
            assert_eq!(
                (j.as_str(), *el, *at, v.as_str()),
                (joint, element, attribute, value)
            );
            assert!(p.contains(problem), "problem {p:?} should say {problem:?}");
            assert_eq!(*line, line_of(&xml, replace.lines().next().unwrap()));
        }
        other => panic!("{value}: {other:?}"),
    }
    says(
        &e,
        &[&format!(
            "joint \"{joint}\" <{element} {attribute}=\"{value}\">"
        )],
    );
}

#[test]
fn nan_in_origin() {
    bad_number(
        "xyz=\"0 0 0.1\"",
        "xyz=\"0 nan 0.1\"",
        "j1",
        "origin",
        "xyz",
        "0 nan 0.1",
        "\"nan\" is not finite",
    );
}

#[test]
fn inf_in_limit_and_axis_and_velocity() {
    bad_number(
        "upper=\"0.5\"",
        "upper=\"inf\"",
        "j2",
        "limit",
        "upper",
        "inf",
        "\"inf\" is not finite",
    );
    bad_number(
        "<axis xyz=\"0 0 1\"/>",
        "<axis xyz=\"0 0 -inf\"/>",
        "j1",
        "axis",
        "xyz",
        "0 0 -inf",
        "not finite",
    );
    bad_number(
        "velocity=\"2\"",
        "velocity=\"infinity\"",
        "j1",
        "limit",
        "velocity",
        "infinity",
        "not finite",
    );
    // A fixed joint's numbers are checked too, though they cannot overflow a joint.
    bad_number(
        "<origin xyz=\"0 0 0.05\"/>",
        "<origin xyz=\"0 0 NaN\"/>",
        "j3",
        "origin",
        "xyz",
        "0 0 NaN",
        "not finite",
    );
}

#[test]
fn unparsable_token() {
    bad_number(
        "rpy=\"0 1.5707963267948966 0\"",
        "rpy=\"1 2 abc\"",
        "j2",
        "origin",
        "rpy",
        "1 2 abc",
        "\"abc\" is not a number",
    );
    bad_number(
        "lower=\"-1\"",
        "lower=\"-1,0\"",
        "j1",
        "limit",
        "lower",
        "-1,0",
        "\"-1,0\" is not a number",
    );
}

#[test]
fn wrong_number_count() {
    bad_number(
        "xyz=\"0.2 0 0\"",
        "xyz=\"1 2 3 4\"",
        "j2",
        "origin",
        "xyz",
        "1 2 3 4",
        "expected 3 numbers, found 4",
    );
    bad_number(
        "<axis xyz=\"1 0 0\"/>",
        "<axis xyz=\"1 0\"/>",
        "j2",
        "axis",
        "xyz",
        "1 0",
        "expected 3 numbers, found 2",
    );
    bad_number(
        "lower=\"0\" upper=\"0.5\"",
        "lower=\"0 0\" upper=\"0.5\"",
        "j2",
        "limit",
        "lower",
        "0 0",
        "expected 1 number, found 2",
    );
    bad_number(
        "xyz=\"0 0 0.1\"",
        "xyz=\"\"",
        "j1",
        "origin",
        "xyz",
        "",
        "expected 3 numbers, found 0",
    );
}

#[test]
fn trailing_garbage_urdf_rs_would_drop() {
    // urdf-rs reads "1 2 3 abc" as [1, 2, 3]; a typo must not vanish.
    bad_number(
        "xyz=\"0.2 0 0\"",
        "xyz=\"1 2 3 abc\"",
        "j2",
        "origin",
        "xyz",
        "1 2 3 abc",
        "\"abc\" is not a number",
    );
}

#[test]
fn bad_number_in_the_real_iiwa_file_names_line_joint_and_token() {
    let (_, text) = drake_iiwa();
    let xml = edit(
        &text,
        "<origin rpy=\"1.570796326794897   0 3.141592653589793\" xyz=\"0 0 0.2025\"/>",
        "<origin rpy=\"1.5 x 0\" xyz=\"0 0 0.2025\"/>",
    );
    let line = line_of(&xml, "rpy=\"1.5 x 0\"");
    assert_eq!(
        line, 88,
        "the drake file changed; fix the expectation below"
    );
    // Written to a file so that the message carries the file name as users see it.
    let path = std::env::temp_dir().join(format!(
        "mmk-urdf-errors-{}-iiwa14.urdf",
        std::process::id()
    ));
    std::fs::write(&path, &xml).unwrap();
    let result = UrdfChain::<7>::from_file(&path, "base", "iiwa_link_ee");
    std::fs::remove_file(&path).ok();
    let e = result.expect_err("accepted rpy=\"1.5 x 0\"");
    assert!(
        matches!(e.kind(), UrdfErrorKind::BadNumber { .. }),
        "{:?}",
        e.kind()
    );
    assert_eq!(e.file(), Some(path.as_path()));
    assert_eq!(
        e.to_string(),
        format!(
            "{}: line 88: joint \"iiwa_joint_2\" <origin rpy=\"1.5 x 0\">: \"x\" is not a number",
            path.display()
        )
    );
}

#[test]
fn zero_axis() {
    let xml = edit(TINY, "<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::ZeroAxis { joint, line, value } => {
            assert_eq!((joint.as_str(), value.as_str()), ("j1", "0 0 0"));
            assert_eq!(*line, line_of(&xml, "<axis xyz=\"0 0 0\"/>"));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["\"j1\"", "zero length"]);
    // Fixed joints often carry a zero axis (TIAGo does); it means nothing there.
    let fixed = edit(
        TINY,
        "<origin xyz=\"0 0 0.05\"/>",
        "<origin xyz=\"0 0 0.05\"/>\n    <axis xyz=\"0 0 0\"/>",
    );
    assert!(UrdfChain::<8>::from_str(&fixed, "base", "tip").is_ok());
}

#[test]
fn origin_with_both_rpy_and_quaternion() {
    let xml = edit(
        TINY,
        "<robot name=\"tiny\">",
        "<robot name=\"tiny\" version=\"1.1\">",
    );
    let xml = edit(
        &xml,
        "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\" quat_xyzw=\"0 0 0 1\"/>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::InvalidJoint { joint, reason, .. } => {
            assert_eq!(joint, "j1");
            assert!(reason.contains("quat_xyzw"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn zero_quaternion() {
    let xml = edit(
        TINY,
        "<robot name=\"tiny\">",
        "<robot name=\"tiny\" version=\"1.1\">",
    );
    let xml = edit(
        &xml,
        "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0 0 0.1\" quat_xyzw=\"0 0 0 0\"/>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::BadNumber {
            joint,
            attribute,
            problem,
            ..
        } => {
            assert_eq!((joint.as_str(), *attribute), ("j1", "quat_xyzw"));
            assert!(problem.contains("zero length"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn huge_numbers_that_overflow_when_folded() {
    // Each number is finite, but folding the fixed joint into j2's origin overflows.
    let xml = edit(
        TINY,
        "<origin xyz=\"0 0 0.05\"/>",
        "<origin xyz=\"1e308 0 0\"/>",
    );
    let xml = edit(&xml, "<child link=\"tip\"/>", "<child link=\"l3\"/>");
    let xml = edit(
        &xml,
        "</robot>",
        "  <link name=\"l3\"/>\n  <joint name=\"j4\" type=\"continuous\">\n    <parent link=\"l3\"/>\n    <child link=\"tip\"/>\n    <origin xyz=\"1e308 0 0\"/>\n  </joint>\n</robot>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::InvalidJoint { joint, reason, .. } => {
            assert_eq!(joint, "j4");
            assert!(reason.contains("not finite"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn two_origin_elements_in_one_joint() {
    let xml = edit(
        TINY,
        "<origin xyz=\"0 0 0.05\"/>",
        "<origin xyz=\"0 0 0.05\"/>\n    <origin xyz=\"0 0 0.07\"/>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::InvalidJoint {
            joint,
            reason,
            line,
        } => {
            assert_eq!(joint, "j3");
            assert!(reason.contains("second <origin>"), "{reason}");
            assert_eq!(*line, line_of(&xml, "<origin xyz=\"0 0 0.07\"/>"));
        }
        other => panic!("{other:?}"),
    }
}

// --- capacity ---------------------------------------------------------------------------

#[test]
fn more_movable_joints_than_the_model_holds() {
    let (path, _) = drake_iiwa();
    let e = UrdfChain::<6>::from_file(&path, "base", "iiwa_link_ee").expect_err("7 joints in 6");
    match e.kind() {
        UrdfErrorKind::TooManyJoints { capacity, found } => assert_eq!((*capacity, *found), (6, 7)),
        other => panic!("{other:?}"),
    }
    says(&e, &["7 movable joints", "6"]);
    // The same file fits a capacity of 7.
    assert!(UrdfChain::<7>::from_file(&path, "base", "iiwa_link_ee").is_ok());
}

// --- xacro ------------------------------------------------------------------------------

#[test]
fn unexpanded_xacro_dollar_paren() {
    let xml = edit(TINY, "xyz=\"0.2 0 0\"", "xyz=\"$(arg offset) 0 0\"");
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::UnexpandedXacro {
            line,
            element,
            attribute,
            value,
        } => {
            assert_eq!(
                (element.as_str(), attribute.as_str(), value.as_str()),
                ("origin", "xyz", "$(arg offset) 0 0")
            );
            assert_eq!(*line, line_of(&xml, "$(arg"));
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["xacro", "$(arg offset) 0 0"]);
}

#[test]
fn unexpanded_xacro_dollar_brace_off_the_chain() {
    // Anywhere in the file, not only on the chain: the whole file is a xacro source.
    let xml = edit(
        TINY,
        "<limit lower=\"-2\" upper=\"2\"",
        "<limit lower=\"${-pi}\" upper=\"2\"",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::UnexpandedXacro {
            element,
            attribute,
            value,
            ..
        } => {
            assert_eq!(
                (element.as_str(), attribute.as_str(), value.as_str()),
                ("limit", "lower", "${-pi}")
            )
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unexpanded_xacro_element() {
    let xml = edit(
        TINY,
        "<link name=\"side\"/>",
        "<link name=\"side\"/>\n  <xacro:include filename=\"arm.xacro\"/>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::UnexpandedXacro { element, line, .. } => {
            assert_eq!(element, "xacro:include");
            assert_eq!(*line, line_of(&xml, "<xacro:include"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unexpanded_xacro_in_the_real_husky_file() {
    let path = paths::urdf("bad_husky_unexpanded_xacro.urdf");
    let e = UrdfChain::<8>::from_file(&path, "base_link", "imu_link").expect_err("xacro left in");
    assert_eq!(e.file(), Some(path.as_path()));
    let text = std::fs::read_to_string(&path).unwrap();
    match e.kind() {
        UrdfErrorKind::UnexpandedXacro {
            line,
            element,
            attribute,
            value,
        } => {
            assert_eq!(*line, line_of(&text, "$(optenv HUSKY_IMU_RPY"));
            assert_eq!(element, "origin");
            assert_eq!(attribute, "rpy");
            assert_eq!(value, "$(optenv HUSKY_IMU_RPY 0 -1.5708 3.1416)");
        }
        other => panic!("{other:?}"),
    }
    says(
        &e,
        &[
            "bad_husky_unexpanded_xacro.urdf",
            "line 97",
            "$(optenv HUSKY_IMU_RPY",
        ],
    );
}

// --- files and the rest of the document -------------------------------------------------

#[test]
fn nonexistent_file() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/no_such_robot.urdf");
    let e = UrdfChain::<7>::from_file(&path, "base", "tip").expect_err("no such file");
    assert!(
        matches!(e.kind(), UrdfErrorKind::Io { .. }),
        "{:?}",
        e.kind()
    );
    assert_eq!(e.file(), Some(path.as_path()));
    says(&e, &[&path.display().to_string(), "cannot read"]);
}

#[test]
fn document_urdf_rs_rejects_elsewhere() {
    // The chain is fine, but a link's box has two sizes: the file is not a valid URDF.
    let xml = edit(
        TINY,
        "<link name=\"side\"/>",
        "<link name=\"side\"><visual><geometry><box size=\"1 2\"/></geometry></visual></link>",
    );
    match fail_tiny(&xml).kind() {
        UrdfErrorKind::InvalidUrdf { message } => assert!(message.contains("1 2"), "{message}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn errors_from_strings_name_no_file() {
    let e = fail(TINY, "base", "nowhere");
    assert_eq!(e.file(), None);
    assert_eq!(e.to_string(), "tip link \"nowhere\" is not in the model");
}

#[test]
fn nesting_deeper_than_any_urdf_is_refused_before_urdf_rs() {
    // urdf-rs's recursive reader overflows the stack on such input (an abort, not an error).
    let nested = |levels: usize| {
        let xml = format!(
            "<gazebo>\n{}{}</gazebo>",
            "<g>".repeat(levels),
            "</g>".repeat(levels)
        );
        edit(
            TINY,
            "<link name=\"base\"/>",
            &format!("<link name=\"base\"/>{xml}"),
        )
    };
    let xml = nested(5000);
    let e = fail_tiny(&xml);
    match e.kind() {
        UrdfErrorKind::NestedTooDeep { line, limit } => {
            assert_eq!(*limit, 64);
            assert_eq!(*line, line_of(&xml, "<gazebo>") + 1);
        }
        other => panic!("{other:?}"),
    }
    says(&e, &["nested more than 64 deep"]);
    // <robot>, <gazebo> and 62 levels below: 64, the limit.
    assert!(UrdfChain::<8>::from_str(&nested(62), "base", "tip").is_ok());
    assert!(matches!(
        fail_tiny(&nested(63)).kind(),
        UrdfErrorKind::NestedTooDeep { .. }
    ));
}
