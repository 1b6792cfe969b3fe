//! Forward kinematics of chains read from real URDF files against pinocchio's numbers
//! (`tests/data/reference/fk_reference.json`, an independent implementation).
#![cfg(feature = "urdf")]

#[path = "data/paths.rs"]
mod paths;

use mm_kinematics::UrdfChain;
use nalgebra::Vector3;
use serde_json::Value;

/// Capacity of the parsed chains; larger than any chain in the reference.
const N: usize = 16;
const TOL: f64 = 1e-9;

fn numbers(v: &Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what} is not an array"))
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("{what}: {x} is not a number"))
        })
        .collect()
}

#[test]
fn chains_match_pinocchio() {
    let path = paths::reference("fk_reference.json");
    let text = std::fs::read_to_string(&path).expect("fk_reference.json is readable");
    let json: Value = serde_json::from_str(&text).expect("fk_reference.json is JSON");
    let cases = json["cases"].as_array().expect("`cases` is an array");

    // Every case in the file is checked; these four must be among them.
    let files: Vec<&str> = cases.iter().filter_map(|c| c["urdf"].as_str()).collect();
    for expected in [
        "iiwa14_drake.urdf",
        "iiwa14_ros_industrial.urdf",
        "iiwa14_pybullet.urdf",
        "tiago_no_hand.urdf",
    ] {
        assert!(
            files.contains(&expected),
            "no reference case for {expected}"
        );
    }

    let mut checked = 0;
    for case in cases {
        let file = case["urdf"].as_str().expect("urdf");
        let base = case["base"].as_str().expect("base");
        let tip = case["tip"].as_str().expect("tip");
        let ctx = format!("{file} {base} -> {tip}");
        let arm = UrdfChain::<N>::from_file(paths::urdf(file), base, tip)
            .unwrap_or_else(|e| panic!("{ctx}: {e}"));

        let names: Vec<&str> = case["joints"]
            .as_array()
            .expect("joints")
            .iter()
            .map(|n| n.as_str().expect("joint name"))
            .collect();
        assert_eq!(arm.joint_names, names, "{ctx}: joint names");
        assert_eq!(arm.chain.dof(), names.len(), "{ctx}: dof");
        assert_eq!((arm.base_link.as_str(), arm.tip_link.as_str()), (base, tip));

        let limits = case["limits"].as_array().expect("limits");
        assert_eq!(limits.len(), names.len(), "{ctx}: one limit pair per joint");
        for ((joint, limit), name) in arm.chain.joints().iter().zip(limits).zip(&names) {
            let lu = numbers(limit, "limit");
            // Both sides parse the same decimal text, so they agree to the last bit.
            assert_eq!(
                [joint.lower, joint.upper],
                [lu[0], lu[1]],
                "{ctx}: limits of {name}"
            );
        }

        let samples = case["samples"].as_array().expect("samples");
        assert!(!samples.is_empty(), "{ctx}: no samples");
        for (k, sample) in samples.iter().enumerate() {
            let qv = numbers(&sample["q"], "q");
            let q = arm.chain.joint_vector(&qv).expect("q fits the chain");
            let p = numbers(&sample["position"], "position");
            let p = Vector3::new(p[0], p[1], p[2]);
            let rows = sample["rotation"].as_array().expect("rotation");
            assert_eq!(rows.len(), 3, "{ctx}: rotation rows");

            let pose = arm.chain.tip_pose(&q);
            let dp = (pose.translation.vector - p).norm();
            assert!(
                dp < TOL,
                "{ctx} sample {k}: tip_pose position off by {dp:e} m"
            );
            let dp = (arm.chain.tip_position(&q) - p).norm();
            assert!(dp < TOL, "{ctx} sample {k}: tip_position off by {dp:e} m");

            let r = pose.rotation.to_rotation_matrix();
            for (i, row) in rows.iter().enumerate() {
                for (j, want) in numbers(row, "rotation row").into_iter().enumerate() {
                    let got = r[(i, j)];
                    assert!(
                        (got - want).abs() < TOL,
                        "{ctx} sample {k}: R[{i}][{j}] = {got}, pinocchio {want}"
                    );
                }
            }
        }
        checked += 1;
    }
    assert_eq!(checked, cases.len());
}
