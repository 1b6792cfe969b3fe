//! Forward kinematics of the iiwa14 on its cart: this crate's chain against the `k` crate on
//! the same chain (`iiwa14_drake.urdf`, `base` → `iiwa_link_ee`).
//!
//! Every call gets a different state from a precomputed ring of random states within the
//! joint limits, so that neither branch prediction nor the optimiser sees a constant input.
//! Targets: `fk/iiwa14_cart` ≤ 60 ns; `fk/iiwa14_cart_batch64` (64 states per iteration
//! through `forward_batch`, at the widest width the CPU has) ≤ 1.28 µs, i.e. 20 ns a state.
//! `fk/iiwa14_cart_batch64_<width>` force each width the CPU offers.
//! Run with `cargo bench -p baornn-benches --bench fk`.

use std::hint::black_box;
use std::path::PathBuf;

use baornn_benches::state_ring;
use criterion::{criterion_group, criterion_main, Criterion};
use mm_kinematics::{iiwa14, MobileManipulator, RobotState, Width};
use nalgebra::Vector3;

/// States per iteration of the batched benchmarks.
const BATCH: usize = 64;

/// Ring length: a power of two (the index wraps with a mask) and small enough for L1.
const RING: usize = 1024;

/// The `k` crate's model of the same robot: the URDF chain with the cart folded into the
/// origin of its root node, so that `end_transform` is the world tip like ours.
struct KRobot {
    chain: k::SerialChain<f64>,
    root: k::Node<f64>,
    mount_height: f64,
}

impl KRobot {
    fn load(robot: &MobileManipulator<7>) -> Self {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../crates/mm-kinematics/tests/data/urdf/iiwa14_drake.urdf");
        let tree = k::Chain::<f64>::from_urdf_file(&path)
            .unwrap_or_else(|e| panic!("fk/k_crate needs {}: {e}", path.display()));
        let end = tree
            .find_link("iiwa_link_ee")
            .expect("iiwa_link_ee in the URDF");
        let chain = k::SerialChain::from_end(end);
        assert_eq!(chain.dof(), 7, "base -> iiwa_link_ee has the 7 arm joints");
        let root = chain.iter().next().expect("a root node").clone();
        // The comparison holds only for an arm mounted at the reference point without yaw.
        let cart = robot.cart().expect("the built-in iiwa14 stands on a cart");
        assert_eq!(cart.mount, Default::default());
        Self {
            chain,
            root,
            mount_height: cart.mount_height,
        }
    }

    /// World tip: the cart pose as the root's origin, then the arm.
    #[inline]
    fn forward(&self, s: &RobotState<7>) -> [f64; 3] {
        use k::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
        self.root.set_origin(Isometry3::from_parts(
            Translation3::new(s.cart.x, s.cart.y, self.mount_height),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), s.cart.psi),
        ));
        self.chain.set_joint_positions_unchecked(&s.q);
        let t = self.chain.end_transform().translation.vector;
        [t.x, t.y, t.z]
    }
}

fn fk(c: &mut Criterion) {
    let robot = iiwa14::<7>();
    let states = state_ring(&robot, RING, 7);
    let k_robot = KRobot::load(&robot);

    // Same chain, same numbers: checked once, outside the timing.
    for s in states.iter().step_by(RING / 16) {
        let ours = robot.forward(s);
        let theirs = k_robot.forward(s);
        let gap = (0..3)
            .map(|i| (ours[i] - theirs[i]).abs())
            .fold(0.0, f64::max);
        assert!(
            gap < 1e-9,
            "k and mm-kinematics disagree by {gap:e} m at {s:?}"
        );
    }

    let mut group = c.benchmark_group("fk");
    let mut i = 0;
    group.bench_function("iiwa14_cart", |b| {
        b.iter(|| {
            i = (i + 1) & (RING - 1);
            robot.forward(black_box(&states[i]))
        })
    });
    // The batch is checked against `forward` bit for bit once, outside the timing.
    let mut out = [Vector3::zeros(); BATCH];
    for w in Width::ALL.into_iter().filter(|w| w.is_available()) {
        robot
            .forward_batch_at(w, &states[..BATCH], &mut out)
            .expect("a valid batch");
        for (s, o) in states.iter().zip(&out) {
            assert_eq!(robot.forward(s), *o, "batch at {w:?} differs from forward");
        }
    }
    let mut j = 0;
    group.bench_function("iiwa14_cart_batch64", |b| {
        b.iter(|| {
            j = (j + BATCH) & (RING - 1);
            robot
                .forward_batch(black_box(&states[j..j + BATCH]), &mut out)
                .expect("a valid batch");
            black_box(&out);
        })
    });
    for w in Width::ALL.into_iter().filter(|w| w.is_available()) {
        group.bench_function(format!("iiwa14_cart_batch64_{}", w.name()), |b| {
            b.iter(|| {
                j = (j + BATCH) & (RING - 1);
                robot
                    .forward_batch_at(w, black_box(&states[j..j + BATCH]), &mut out)
                    .expect("a valid batch");
                black_box(&out);
            })
        });
    }
    group.bench_function("iiwa14_arm", |b| {
        b.iter(|| {
            i = (i + 1) & (RING - 1);
            robot.arm_forward(black_box(&states[i].q))
        })
    });
    group.bench_function("k_crate", |b| {
        b.iter(|| {
            i = (i + 1) & (RING - 1);
            k_robot.forward(black_box(&states[i]))
        })
    });
    group.finish();
}

criterion_group!(benches, fk);
criterion_main!(benches);
