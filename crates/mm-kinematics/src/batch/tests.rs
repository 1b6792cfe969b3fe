//! The batched kinematics against the single-state path, bit for bit, at every width this
//! processor offers. Unit tests (not integration tests) so that the generic kernels are
//! compiled at the crate's optimisation level and run at the speed they ship with.

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{BatchError, StateRows, TipRows, Width};
use crate::cart::{CartMount, CartPose, DiffDriveCart};
use crate::chain::{ChainBuilder, SerialChain};
use crate::iiwa14::iiwa14;
use crate::joint::{Joint, JointKind};
use crate::math::RigidTransform;
use crate::robot::{MobileManipulator, RobotState};

const CAP: usize = 8;

fn widths() -> impl Iterator<Item = Width> {
    Width::available_reported("mm-kinematics batch tests")
}

fn angle(rng: &mut Xoshiro256PlusPlus) -> f64 {
    // Mostly joint-range angles, sometimes large ones and, rarely, beyond the fast range
    // reduction (|x| ≥ 1e5), where the per-lane libm fallback must take over.
    match rng.random_range(0..20u32) {
        0 => rng.random_range(-2.0e5..2.0e5),
        1 => rng.random_range(-100.0..100.0),
        _ => rng.random_range(-3.2..3.2),
    }
}

fn random_chain(rng: &mut Xoshiro256PlusPlus, dof: usize) -> SerialChain<CAP> {
    let mut b = ChainBuilder::<CAP>::new();
    let frames: [[f64; 3]; 9] =
        core::array::from_fn(|_| [0; 3].map(|_| rng.random_range(-3.2..3.2)));
    for (i, frame) in frames.iter().enumerate().take(dof) {
        if rng.random_range(0..4u32) == 0 {
            let xyz = [0; 3].map(|_| rng.random_range(-0.3..0.3));
            b.fixed(RigidTransform::from_xyz_rpy(xyz, frames[7 - i]));
        }
        let kind = match rng.random_range(0..5u32) {
            0 => JointKind::Prismatic,
            1 => JointKind::Continuous,
            _ => JointKind::Revolute,
        };
        let xyz = [0; 3].map(|_| rng.random_range(-0.5..0.5));
        let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let axis = if axis.norm() < 0.1 {
            Vector3::z()
        } else {
            axis
        };
        let joint = Joint::new(
            kind,
            RigidTransform::from_xyz_rpy(xyz, *frame),
            axis,
            -3.0,
            3.0,
            1.0,
        )
        .unwrap();
        b.joint(joint);
    }
    let tip_xyz = [0; 3].map(|_| rng.random_range(-0.2..0.2));
    b.fixed(RigidTransform::from_xyz_rpy(tip_xyz, frames[8]));
    b.build().unwrap()
}

fn random_robot(rng: &mut Xoshiro256PlusPlus, dof: usize) -> MobileManipulator<CAP> {
    let chain = random_chain(rng, dof);
    let mount = CartMount {
        xyz: [0; 3].map(|_| rng.random_range(-0.3..0.3)),
        yaw: rng.random_range(-3.2..3.2),
    };
    let cart = DiffDriveCart::default().with_mount(mount).unwrap();
    MobileManipulator::new(cart, chain).unwrap()
}

fn random_state(rng: &mut Xoshiro256PlusPlus, dof: usize) -> RobotState<CAP> {
    let cart = CartPose {
        x: rng.random_range(-50.0..50.0),
        y: rng.random_range(-50.0..50.0),
        psi: angle(rng),
    };
    let mut q = [0.0; CAP];
    for qi in &mut q[..dof] {
        *qi = angle(rng);
    }
    RobotState { cart, q }
}

fn same_bits(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    a.iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn the_baseline_is_always_there_and_detect_picks_an_available_width() {
    assert!(Width::Baseline.is_available());
    assert!(Width::detect().is_available());
    for w in Width::ALL {
        if w.lanes() > Width::detect().lanes() {
            assert!(!w.is_available() || w == Width::detect());
        }
    }
}

/// States copied entry by entry into rows of their own, the first `joints` joint rows filled
/// and the rest left empty.
struct OwnedRows {
    x: Vec<f64>,
    y: Vec<f64>,
    psi: Vec<f64>,
    q: Vec<Vec<f64>>,
}

impl OwnedRows {
    fn of(states: &[RobotState<CAP>], joints: usize) -> Self {
        let entry = |i: usize| -> Vec<f64> { states.iter().map(|s| s.get(i)).collect() };
        OwnedRows {
            x: entry(0),
            y: entry(1),
            psi: entry(2),
            q: (0..CAP)
                .map(|j| if j < joints { entry(3 + j) } else { Vec::new() })
                .collect(),
        }
    }

    fn rows(&self) -> StateRows<'_, CAP> {
        StateRows {
            x: &self.x,
            y: &self.y,
            psi: &self.psi,
            q: core::array::from_fn(|j| &self.q[j][..]),
        }
    }
}

/// Tips of states held entry by entry ([`MobileManipulator::forward_rows_at`]), back as
/// vectors; rows past `dof` are left empty, as a caller with a smaller arm may leave them.
fn forward_rows(
    robot: &MobileManipulator<CAP>,
    width: Width,
    states: &[RobotState<CAP>],
) -> Vec<Vector3<f64>> {
    let owned = OwnedRows::of(states, robot.dof());
    let rows = owned.rows();
    let n = states.len();
    let (mut tx, mut ty, mut tz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let out = TipRows {
        x: &mut tx,
        y: &mut ty,
        z: &mut tz,
    };
    robot.forward_rows_at(width, rows, out).unwrap();
    (0..n).map(|i| Vector3::new(tx[i], ty[i], tz[i])).collect()
}

/// 10^4 random batches: robots of 1..=8 joints (revolute, continuous, prismatic, fixed
/// frames, mounted off-centre and yawed), lengths 1..=41 (mostly not a multiple of 2, 4 or
/// 8), each evaluated at every available width: world tips of states (as structs and entry
/// by entry) and arm tips.
#[test]
fn batches_equal_single_states_bit_for_bit_at_every_width() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let mut states = [RobotState::<CAP>::default(); 41];
    let mut q = [[0.0; CAP]; 41];
    let mut out = [Vector3::zeros(); 41];
    let mut lengths_not_multiple = 0;
    for batch in 0..10_000 {
        let dof = 1 + batch % CAP;
        let robot = random_robot(&mut rng, dof);
        let len = rng.random_range(1..=41usize);
        if len % 8 != 0 {
            lengths_not_multiple += 1;
        }
        for (s, qi) in states[..len].iter_mut().zip(&mut q[..len]) {
            *s = random_state(&mut rng, dof);
            *qi = s.q;
        }
        for w in widths() {
            robot
                .forward_batch_at(w, &states[..len], &mut out[..len])
                .unwrap();
            for (k, (s, o)) in states[..len].iter().zip(&out[..len]).enumerate() {
                let want = robot.forward(s);
                assert!(
                    same_bits(o, &want),
                    "batch {batch} state {k} width {w:?} dof {dof}: {o:?} != {want:?}"
                );
            }
            let rows = forward_rows(&robot, w, &states[..len]);
            for (k, (s, o)) in states[..len].iter().zip(&rows).enumerate() {
                let want = robot.forward(s);
                assert!(
                    same_bits(o, &want),
                    "rows: batch {batch} state {k} width {w:?} dof {dof}: {o:?} != {want:?}"
                );
            }
            robot
                .arm()
                .tip_positions_at(w, &q[..len], &mut out[..len])
                .unwrap();
            for (k, (qi, o)) in q[..len].iter().zip(&out[..len]).enumerate() {
                let want = robot.arm().tip_position(qi);
                assert!(
                    same_bits(o, &want),
                    "arm: batch {batch} state {k} width {w:?}"
                );
            }
        }
    }
    // 36 of the 41 lengths are not a multiple of 8.
    assert!(lengths_not_multiple > 8_000, "{lengths_not_multiple}");
}

/// Two vectors of row states at a time (the path 32-register widths take) equal `forward`
/// bit for bit at every vector width this processor has, whatever its register count: the
/// pair blocks forced here, then single vectors for the rest.
#[test]
fn row_blocks_in_pairs_equal_single_states_bit_for_bit() {
    struct Pairs<'a> {
        robot: &'a MobileManipulator<CAP>,
        states: StateRows<'a, CAP>,
        out: TipRows<'a>,
    }
    impl pulp::WithSimd for Pairs<'_> {
        type Output = usize;
        fn with_simd<S: pulp::Simd>(self, simd: S) -> usize {
            let links = super::ChainLanes::new(simd, self.robot.mounted());
            let mut out = self.out;
            let start = super::rows_blocks::<S, CAP, 2>(simd, &links, &self.states, &mut out, 0);
            super::rows_blocks::<S, CAP, 1>(simd, &links, &self.states, &mut out, start);
            start
        }
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let mut paired = 0;
    for batch in 0..2_000 {
        let dof = 1 + batch % CAP;
        let robot = random_robot(&mut rng, dof);
        let len = rng.random_range(1..=41usize);
        let states: Vec<RobotState<CAP>> = (0..len).map(|_| random_state(&mut rng, dof)).collect();
        let owned = OwnedRows::of(&states, CAP);
        for w in widths().filter(|&w| w != Width::Baseline) {
            let (mut tx, mut ty, mut tz) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
            let job = Pairs {
                robot: &robot,
                states: owned.rows(),
                out: TipRows {
                    x: &mut tx,
                    y: &mut ty,
                    z: &mut tz,
                },
            };
            let Ok(start) = w.vectorize(job) else {
                panic!("{w:?} is available");
            };
            paired += start;
            for (k, s) in states.iter().enumerate() {
                let got = Vector3::new(tx[k], ty[k], tz[k]);
                let want = robot.forward(s);
                assert!(
                    same_bits(&got, &want),
                    "batch {batch} state {k} width {w:?} dof {dof}: {got:?} != {want:?}"
                );
            }
        }
    }
    // Unless this processor has no vector width at all, most batches had pairs.
    assert!(
        paired > 10_000 || widths().all(|w| w == Width::Baseline),
        "{paired}"
    );
}

#[test]
fn nan_states_give_nan_like_the_single_state_path() {
    let robot: MobileManipulator<CAP> = iiwa14();
    let mut states = [robot.home(); 5];
    states[2].q[3] = f64::NAN;
    states[4].cart.psi = f64::NAN;
    let mut out = [Vector3::zeros(); 5];
    for w in widths() {
        robot.forward_batch_at(w, &states, &mut out).unwrap();
        let rows = forward_rows(&robot, w, &states);
        for (s, o) in states.iter().zip(out.iter().chain(&rows)) {
            let want = robot.forward(s);
            for (a, b) in o.iter().zip(want.iter()) {
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
            }
        }
        assert!(out[2].x.is_nan() && out[4].x.is_nan() && out[0].x.is_finite());
        assert!(rows[2].x.is_nan() && rows[4].x.is_nan() && rows[0].x.is_finite());
    }
}

#[test]
fn bad_batches_are_typed_errors_and_leave_the_output_alone() {
    let robot: MobileManipulator<7> = iiwa14();
    let states = [robot.home(); 3];
    let mut out = [Vector3::new(1.0, 2.0, 3.0); 2];
    assert_eq!(
        robot.forward_batch(&states, &mut out),
        Err(BatchError::LengthMismatch { states: 3, out: 2 })
    );
    assert_eq!(out[0], Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(robot.forward_batch(&[], &mut []), Err(BatchError::Empty));
    assert_eq!(
        robot.arm().tip_positions(&[], &mut []),
        Err(BatchError::Empty)
    );
    let (x, short, q) = ([0.0; 3], [0.0; 2], [0.0; 3]);
    let mut rows = StateRows {
        x: &x,
        y: &x,
        psi: &x,
        q: [&q[..]; 7],
    };
    rows.q[4] = &short;
    let (mut tx, mut ty, mut tz) = ([9.0; 3], [9.0; 3], [9.0; 2]);
    // The tips are 3, 3 and 2 long: with every row of length 3, z is the short one.
    let mut tips_of = |rows| {
        let tips = TipRows {
            x: &mut tx,
            y: &mut ty,
            z: &mut tz[..],
        };
        robot.forward_rows(rows, tips)
    };
    assert_eq!(
        tips_of(rows),
        Err(BatchError::RowLength {
            entry: 7,
            len: 2,
            expected: 3
        })
    );
    rows.q[4] = &q;
    assert_eq!(
        tips_of(rows),
        Err(BatchError::LengthMismatch { states: 3, out: 2 })
    );
    assert_eq!(tx, [9.0; 3]);
    let none = StateRows::<7> {
        x: &[],
        y: &[],
        psi: &[],
        q: [&[]; 7],
    };
    assert_eq!(
        robot.forward_rows(
            none,
            TipRows {
                x: &mut [],
                y: &mut [],
                z: &mut []
            }
        ),
        Err(BatchError::Empty)
    );
    for w in Width::ALL {
        let r = robot.forward_batch_at(w, &states, &mut [Vector3::zeros(); 3]);
        assert_eq!(r.is_ok(), w.is_available());
        if !w.is_available() {
            assert_eq!(r, Err(BatchError::WidthUnavailable(w)));
        }
    }
}

fn same_pose(a: &CartPose, b: &CartPose) -> bool {
    [a.x, a.y, a.psi]
        .iter()
        .zip([b.x, b.y, b.psi])
        .all(|(p, q)| p.to_bits() == q.to_bits())
}

/// The batched base projection equals `Base::project` pose by pose, bit for bit (poses and
/// commands), at every width, for carts with and without an offset (turns small enough for
/// the series and beyond it, NaN proposals, batch lengths that are not a multiple of the
/// lanes), a fixed base, an omnidirectional one and a rail.
#[test]
fn batched_base_projection_equals_project_bit_for_bit_at_every_width() {
    use crate::base::{Base, BaseCommand, OmniBase, RailBase};
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let carts = [0.0, 0.3, -0.2].map(|d| {
        Base::DiffDrive(DiffDriveCart {
            offset: d,
            ..DiffDriveCart::default()
        })
    });
    let bases = [
        carts[0],
        carts[1],
        carts[2],
        Base::Fixed,
        Base::Omni(OmniBase::new(0.8, 0.6, 1.2).unwrap()),
        Base::Rail(RailBase::new(0.5).unwrap()),
    ];
    let mut checked = [0usize; 2];
    for round in 0..3000 {
        let base = bases[round % bases.len()];
        let ts = [0.01, 0.05, 0.5][rng.random_range(0..3usize)];
        let from = CartPose {
            x: rng.random_range(-3.0..3.0),
            y: rng.random_range(-3.0..3.0),
            psi: rng.random_range(-4.0..4.0),
        };
        let sc = crate::math::sin_cos(from.psi);
        let len = rng.random_range(1..=19usize);
        // Mostly one tick's reach, sometimes far (wheels clamped, large turns at a long
        // Ts), rarely NaN.
        let reach = [0.02, 0.5, 5.0][rng.random_range(0..3usize)];
        let proposals: Vec<CartPose> = (0..len)
            .map(|_| {
                let mut p = CartPose {
                    x: from.x + rng.random_range(-reach..reach),
                    y: from.y + rng.random_range(-reach..reach),
                    psi: from.psi + rng.random_range(-reach..reach),
                };
                if rng.random_range(0..50u32) == 0 {
                    p.psi = f64::NAN;
                }
                p
            })
            .collect();
        let expected: Vec<_> = proposals
            .iter()
            .map(|p| base.project(from, sc, *p, ts))
            .collect();
        for width in widths() {
            let mut x: Vec<f64> = proposals.iter().map(|p| p.x).collect();
            let mut y: Vec<f64> = proposals.iter().map(|p| p.y).collect();
            let mut psi: Vec<f64> = proposals.iter().map(|p| p.psi).collect();
            let mut commands = vec![BaseCommand::None; len];
            let rows = super::PoseRows {
                x: &mut x,
                y: &mut y,
                psi: &mut psi,
            };
            base.project_batch_at(width, from, sc, ts, rows, &mut commands)
                .unwrap();
            for (i, (pose, command)) in expected.iter().enumerate() {
                let got = CartPose {
                    x: x[i],
                    y: y[i],
                    psi: psi[i],
                };
                assert!(
                    same_pose(&got, pose),
                    "{width:?} {base:?} pose {i}: {got:?} against {pose:?}"
                );
                let (a, na) = commands[i].values();
                let (b, nb) = command.values();
                assert_eq!(na, nb);
                assert!(
                    a.iter().zip(&b).all(|(p, q)| p.to_bits() == q.to_bits()),
                    "{width:?} {base:?} command {i}: {a:?} against {b:?}"
                );
                checked[usize::from(matches!(base, Base::DiffDrive(_)))] += 1;
            }
        }
    }
    assert!(checked[1] > 10_000, "{checked:?}");
}
