//! The built-in iiwa14 (data in the crate, no parsing) against the chain read from the Drake
//! URDF it was transcribed from.
#![cfg(feature = "urdf")]

#[path = "data/paths.rs"]
mod paths;

use mm_kinematics::{iiwa14_chain, SerialChain, UrdfChain, IIWA14_JOINT_NAMES};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const SAMPLES: usize = 20_000;

fn parsed() -> UrdfChain<7> {
    let file = paths::urdf("iiwa14_drake.urdf");
    UrdfChain::from_file(&file, "base", "iiwa_link_ee").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn names_limits_and_velocities_match_the_drake_file() {
    let urdf = parsed();
    let builtin: SerialChain<7> = iiwa14_chain();
    assert_eq!(urdf.robot_name, "iiwa14");
    assert_eq!(urdf.joint_names, IIWA14_JOINT_NAMES);
    assert_eq!(builtin.dof(), urdf.chain.dof());
    for ((a, b), name) in builtin
        .joints()
        .iter()
        .zip(urdf.chain.joints())
        .zip(IIWA14_JOINT_NAMES)
    {
        assert_eq!(a.kind, b.kind, "{name}: kind");
        assert_eq!(a.lower, b.lower, "{name}: lower");
        assert_eq!(a.upper, b.upper, "{name}: upper");
        assert_eq!(a.max_velocity, b.max_velocity, "{name}: velocity");
        assert_eq!(a.axis, b.axis, "{name}: axis");
    }
    // README: ±170/120/170/120/170/120/175 deg and 85/85/100/75/130/135/135 deg/s.
    let deg = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0_f64];
    let vel = [85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0_f64];
    for (i, j) in urdf.chain.joints().iter().enumerate() {
        assert!(
            (j.upper - deg[i].to_radians()).abs() < 1e-10,
            "joint {i} upper"
        );
        assert!(
            (j.lower + deg[i].to_radians()).abs() < 1e-10,
            "joint {i} lower"
        );
        assert!(
            (j.max_velocity - vel[i].to_radians()).abs() < 1e-12,
            "joint {i} velocity"
        );
    }
}

#[test]
fn forward_kinematics_matches_the_drake_file() {
    let urdf = parsed();
    let builtin: SerialChain<7> = iiwa14_chain();
    let (lower, upper) = (builtin.lower(), builtin.upper());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x0001_1a14);
    let (mut worst_p, mut worst_r) = (0.0_f64, 0.0_f64);
    for _ in 0..SAMPLES {
        let q: [f64; 7] = core::array::from_fn(|i| rng.random_range(lower[i]..=upper[i]));
        let (a, b) = (builtin.tip_position(&q), urdf.chain.tip_position(&q));
        worst_p = worst_p.max((a - b).norm());
        let (pa, pb) = (builtin.tip_pose(&q), urdf.chain.tip_pose(&q));
        worst_p = worst_p.max((pa.translation.vector - pb.translation.vector).norm());
        // Matrix entries, not `angle_to`: acos near 1 cannot resolve below ~1e-8 rad.
        let (ra, rb) = (
            pa.rotation.to_rotation_matrix(),
            pb.rotation.to_rotation_matrix(),
        );
        worst_r = worst_r.max((ra.matrix() - rb.matrix()).amax());
        // The pose and the fast position path agree with each other too.
        assert!((pa.translation.vector - a).norm() < 1e-12, "q = {q:?}");
    }
    assert!(
        worst_p < 1e-12,
        "tip position differs by up to {worst_p:e} m"
    );
    assert!(
        worst_r < 1e-12,
        "tip rotation entries differ by up to {worst_r:e}"
    );
    // Zero joints: the flange 1.306 m straight above the base (README).
    let home = builtin.tip_position(&[0.0; 7]);
    assert!((home.z - 1.306).abs() < 1e-12 && home.xy().norm() < 1e-12);
}

#[test]
fn builtin_data_is_the_parsed_data() {
    let urdf = parsed();
    // Same decimal literals, same arithmetic: the stored chains are bit-identical.
    assert_eq!(urdf.chain, iiwa14_chain::<7>());
}
