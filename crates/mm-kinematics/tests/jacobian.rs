//! The position Jacobian against central finite differences of the forward kinematics.

use mm_kinematics::prelude::*;
use mm_kinematics::{Base, CartMount, CartPose, DiffDriveCart, OmniBase, RailBase, RigidTransform};
use nalgebra::Vector3;

fn robots() -> Vec<MobileManipulator<7>> {
    let carts = [
        DiffDriveCart::default(),
        DiffDriveCart {
            offset: 0.3,
            mount: CartMount {
                xyz: [0.1, -0.05, 0.02],
                yaw: 0.4,
            },
            ..DiffDriveCart::default()
        },
    ];
    let mut out: Vec<_> = carts
        .into_iter()
        .map(|c| MobileManipulator::new(c, iiwa14_chain()).unwrap())
        .collect();
    let mount = RigidTransform::from_xyz_rpy([0.2, 0.1, 0.5], [0.1, -0.2, 0.7]);
    let omni = OmniBase::new(1.5, 1.2, 2.0).unwrap();
    // Limits above 1: the base columns below are checked by integrating unit commands.
    let rail = RailBase::new(1.5).unwrap();
    for base in [Base::Fixed, Base::Omni(omni), Base::Rail(rail)] {
        out.push(MobileManipulator::with_base(base, mount, iiwa14_chain()).unwrap());
    }
    out
}

/// The `k`-th of a deterministic spread of states: joints `amplitude·sin(step·(7k + j))`,
/// the base anywhere on the unit square, headings over many turns.
fn state_at(robot: &MobileManipulator<7>, k: usize, step: f64, amplitude: f64) -> RobotState<7> {
    let mut s = robot.home();
    for j in 0..7 {
        s.q[j] = ((k * 7 + j) as f64 * step).sin() * amplitude;
    }
    s.cart.x = (k as f64 * 0.3).cos();
    s.cart.y = (k as f64 * 0.2).sin();
    s.cart.psi = k as f64 * 0.37 - 10.0;
    s
}

#[test]
fn jacobian_matches_finite_differences_for_every_base() {
    for robot in robots() {
        let nb = robot.base().columns();
        for k in 0..50 {
            let s = state_at(&robot, k, 0.731, 1.5);
            let mut jq = [Vector3::zeros(); 7];
            let mut jb = [Vector3::zeros(); 3];
            let (p, b) = robot.jacobian(&s, &mut jq, &mut jb);
            assert_eq!(b, nb);
            assert!((p - robot.forward(&s)).norm() < 1e-12);
            let h = 1e-6;
            for (j, col) in jq.iter().enumerate() {
                let (mut a, mut b) = (s, s);
                a.q[j] += h;
                b.q[j] -= h;
                let fd = (robot.forward(&a) - robot.forward(&b)) / (2.0 * h);
                assert!((fd - col).norm() < 1e-7, "joint {j}: {fd} vs {col}");
            }
            // Base columns: tip velocity per unit command, from integrating a short time.
            for (i, col) in jb[..nb].iter().enumerate() {
                let unit = |x: f64| {
                    let mut v = [0.0; 3];
                    v[i] = x;
                    v
                };
                let (mut a, mut b) = (s, s);
                a.cart = robot.base().integrate(s.cart, unit(1.0), h).0;
                b.cart = robot.base().integrate(s.cart, unit(-1.0), h).0;
                let fd = (robot.forward(&a) - robot.forward(&b)) / (2.0 * h);
                assert!(
                    (fd - col).norm() < 1e-7,
                    "{} column {i}: {fd} vs {col}",
                    robot.base().kind()
                );
            }
        }
    }
}

/// A rail base's one Jacobian column is the tip's motion when the carriage slides along the
/// rail, from the forward kinematics with the base pose moved by hand (not through
/// `Base::integrate`, which the column was defined by): x, y shifted by ±h·(cos ψ, sin ψ),
/// ψ kept. Its angular column is zero: sliding does not turn the tip.
#[test]
fn rail_column_is_the_finite_difference_along_the_rail() {
    let mount = RigidTransform::from_xyz_rpy([0.2, 0.1, 0.5], [0.1, -0.2, 0.7]);
    let base = Base::Rail(RailBase::new(0.5).unwrap());
    let robot = MobileManipulator::<7>::with_base(base, mount, iiwa14_chain()).unwrap();
    for k in 0..50 {
        let s = state_at(&robot, k, 0.731, 1.5);
        let mut jq = [Vector3::zeros(); 7];
        let mut jb = [Vector3::zeros(); 3];
        let (_, nb) = robot.jacobian(&s, &mut jq, &mut jb);
        assert_eq!(nb, 1);
        let h = 1e-6;
        let shifted = |d: f64| {
            let mut t = s;
            t.cart = CartPose {
                x: s.cart.x + d * s.cart.psi.cos(),
                y: s.cart.y + d * s.cart.psi.sin(),
                psi: s.cart.psi,
            };
            robot.forward(&t)
        };
        let fd = (shifted(h) - shifted(-h)) / (2.0 * h);
        assert!((fd - jb[0]).norm() < 1e-7, "state {k}: {fd} vs {}", jb[0]);
        let pose = robot.pose_jacobian(&s);
        assert_eq!(pose.base_columns, 1);
        assert!((pose.base_linear[0] - jb[0]).norm() < 1e-12);
        assert_eq!(pose.base_angular[0], Vector3::zeros());
    }
}

#[test]
fn forward_pair_equals_two_forward_calls() {
    let robot = MobileManipulator::<7>::new(
        DiffDriveCart {
            offset: 0.2,
            ..DiffDriveCart::default()
        },
        iiwa14_chain(),
    )
    .unwrap();
    for k in 0..200 {
        let mut a = robot.home();
        let mut b = robot.home();
        for j in 0..7 {
            a.q[j] = ((k * 7 + j) as f64 * 0.41).sin() * 2.0;
            b.q[j] = ((k * 5 + j) as f64 * 0.77).cos() * 2.0;
        }
        a.cart.psi = k as f64 * 0.1;
        b.cart.x = -(k as f64) * 0.01;
        let [pa, pb] = robot.forward_pair(&a, &b);
        assert_eq!(pa, robot.forward(&a));
        assert_eq!(pb, robot.forward(&b));
    }
}

/// `forward_rotation` starts from the tip rotation's columns instead of multiplying it by the
/// unit x and y: the same IEEE operations on every non-zero term, so the same values (`==`,
/// which only a zero's sign could tell apart) as `forward_directions` of x and y, and its
/// position is `forward`'s, on every base kind.
#[test]
fn forward_rotation_equals_forward_directions_of_x_and_y() {
    for robot in robots() {
        for k in 0..500 {
            let s = state_at(&robot, k, 0.37, 2.9);
            let (p, r) = robot.forward_rotation(&s);
            let (pd, [x, y]) = robot.forward_directions(&s, &[Vector3::x(), Vector3::y()]);
            assert_eq!(p, robot.forward(&s));
            assert_eq!(p, pd);
            assert_eq!(r.matrix().column(0), x);
            assert_eq!(r.matrix().column(1), y);
            assert_eq!(r.matrix().column(2), x.cross(&y));
        }
    }
}
