//! A `#![no_std]`, `#![no_main]` binary without a global allocator that calls the kinematics
//! (and, with the `solvers` feature, the solvers) so that their code is really compiled and
//! linked into an executable.
//!
//! It is never run. It fails to build if anything in its dependency graph links `std` (a
//! second `panic_impl` lang item, E0152) or `alloc` (no global allocator), and fails to link
//! if the code it reaches needs a symbol nobody provides; `ci/no-std-check.sh` then rejects
//! any C-library symbol beyond the memory routines `core` expects from the platform.
#![no_std]
#![no_main]
#![forbid(unsafe_code)]

use core::hint::black_box;
use core::panic::PanicInfo;

use mm_kinematics::collision::{
    clearance, clearance_at_least, iiwa14_collision_model, Capsule, HalfSpace, Obstacle,
    ObstacleSet, OrientedBox, Sphere,
};
use mm_kinematics::{
    iiwa14, iiwa14_chain, Base, CartPose, MobileManipulator, OmniBase, RigidTransform, RobotState,
    Width,
};
use nalgebra::Vector3;

/// Forward kinematics of the built-in robot and one tick of every base kind, on inputs the
/// optimiser cannot see through.
fn exercise() -> f64 {
    let robot = iiwa14::<7>();
    let mut state: RobotState<7> = black_box(robot.home());
    state.q = black_box([0.1, -0.4, 0.3, 1.2, -0.2, 0.5, 0.0]);
    let tip = robot.forward(&state);
    let mut total = tip.x + tip.y + tip.z;
    let omni = OmniBase::new(1.0, 1.0, 1.0).map_or(Base::Fixed, Base::Omni);
    for base in [*robot.base(), Base::Fixed, omni] {
        let Ok(r) =
            MobileManipulator::<7>::with_base(base, RigidTransform::IDENTITY, iiwa14_chain())
        else {
            return f64::NAN;
        };
        let (pose, _) = r.base().integrate(
            black_box(CartPose::default()),
            black_box([2.0, 3.0, 0.5]),
            0.01,
        );
        let back = r.base().command_between(CartPose::default(), pose, 0.01);
        total += pose.x + back.values().0[0] + r.forward(&state).z;
    }
    total + collision(&robot, &state) + batch(&robot, &state)
}

/// The batched kinematics at every width this CPU offers (the dispatch links all three).
fn batch(robot: &MobileManipulator<7>, state: &RobotState<7>) -> f64 {
    let mut batch = [*state; 5];
    batch[3].q[2] = black_box(0.7);
    let mut tips = [Vector3::zeros(); 5];
    let mut total = 0.0;
    for width in Width::ALL {
        if robot.forward_batch_at(width, &batch, &mut tips).is_ok() {
            total += tips[3].x;
        }
    }
    if robot.forward_batch(&batch, &mut tips).is_ok() {
        total += tips[4].y;
    }
    total
}

/// The clearance of the built-in collision model against one obstacle of each kind, held in
/// caller-owned storage.
fn collision(robot: &mm_kinematics::MobileManipulator<7>, state: &RobotState<7>) -> f64 {
    use nalgebra::Matrix3;
    let model = iiwa14_collision_model::<8>();
    let mut obstacles = ObstacleSet::<4>::new();
    let v = |x: f64, y: f64, z: f64| black_box(Vector3::new(x, y, z));
    let built = [
        HalfSpace::new(v(0.0, 0.0, 1.0), 0.0).map(Obstacle::from),
        Sphere::new(v(0.6, 0.0, 1.0), 0.1).map(Obstacle::from),
        Capsule::new(v(-0.5, 0.5, 0.0), v(-0.5, 0.5, 2.0), 0.1).map(Obstacle::from),
        OrientedBox::new(v(0.8, 0.0, 0.3), v(0.3, 0.4, 0.3), Matrix3::identity())
            .map(Obstacle::from),
    ];
    for o in built.into_iter().flatten() {
        let _ = obstacles.push(o);
    }
    let poses = robot.link_poses(state);
    let mut total = 0.0;
    if let Ok(c) = clearance(&model, &poses, obstacles.as_slice()) {
        total += c.distance;
    }
    if let Ok(true) = clearance_at_least(&model, &poses, obstacles.as_slice(), black_box(0.05)) {
        total += 1.0;
    }
    total
}

/// One tick of each solver on the paper's circle, from home, BAORNN and DLS ticks with a
/// clearance constraint, and a DLS tick of the pose task (its 6 × 6 algebra included).
#[cfg(feature = "solvers")]
fn solvers() -> f64 {
    use baornn_core::{Baornn, BaornnParams, Circle, Dls, DlsParams, Pso, PsoParams};
    use baornn_core::{Target, TaskObjective, TrackingProblem, TrackingSolver, Trajectory};

    let Ok(problem) = TrackingProblem::paper(iiwa14::<7>(), black_box(0.01)) else {
        return f64::NAN;
    };
    let start = problem.robot().home();
    let target = Circle::paper().position(black_box(0.01));
    let mut total = 0.0;
    if let Ok(mut baornn) = Baornn::new(BaornnParams::paper(), black_box(42)) {
        if let Ok(out) = baornn.tick(&problem, &start, &target.into()) {
            total += out.objective;
        }
    }
    // The clearance constraint (a pillar): its per-candidate test in BAORNN and DLS.
    let mut pillar = ObstacleSet::new();
    let a = black_box(Vector3::new(1.1, 0.0, 0.0));
    if let Ok(c) = Capsule::new(a, a + Vector3::z() * 2.5, 0.05) {
        let _ = pillar.push(c);
    }
    let constrained =
        baornn_core::ClearanceConstraint::new(iiwa14_collision_model(), pillar, black_box(0.05))
            .and_then(|c| problem.clone().with_clearance(c));
    if let Ok(constrained) = constrained {
        if let Ok(mut baornn) = Baornn::new(BaornnParams::paper(), black_box(43)) {
            if let Ok(out) = baornn.tick(&constrained, &start, &target.into()) {
                total += out.objective;
            }
        }
        if let Ok(mut dls) = Dls::<7>::new(DlsParams::default()) {
            if let Ok(out) = dls.tick(&constrained, &start, &target.into()) {
                total += out.objective;
            }
        }
    }
    if let Ok(mut pso) = Pso::<7, 100>::new(PsoParams::default(), black_box(42)) {
        if let Ok(out) = pso.tick(&problem, &start, &target.into()) {
            total += out.objective;
        }
    }
    // Acceleration limits around a moving start: the braking box and the limited base.
    let limits = baornn_core::AccelerationLimits::uniform(black_box(2.0), black_box(5.0));
    if let Ok(accel) = limits.and_then(|l| problem.clone().with_acceleration_limits(l)) {
        let mut moving = baornn_core::Motion::<7>::REST;
        moving.joint_velocities[1] = black_box(0.3);
        if let Ok(mut baornn) = Baornn::new(BaornnParams::paper(), black_box(44)) {
            if let Ok(out) = baornn.tick_from(&accel, &start, &moving, &target.into()) {
                total += out.objective;
            }
        }
        if let Ok(mut dls) = Dls::<7>::new(DlsParams::default()) {
            if let Ok(out) = dls.tick_from(&accel, &start, &moving, &target.into()) {
                total += out.objective;
            }
        }
    }
    let pose = problem.clone().with_objective(TaskObjective::<7>::pose());
    let goal = Target {
        // The tip's own orientation at home: a rotation without naming nalgebra here.
        rotation: Some(problem.robot().forward_rotation(&black_box(start)).1),
        ..Target::from(target)
    };
    if let Ok(mut dls) = Dls::<7>::new(DlsParams::default()) {
        if let Ok(out) = dls.tick(&pose, &start, &goal) {
            total += out.objective;
        }
    }
    total
}

/// A PSO controller as an embedded target would hold it: a writable `static` of the const
/// `Pso::unseeded()`, all zero bits, so it lands in `.bss` (RAM, no flash image); the
/// script checks its section. A target reaches it through a critical-section mutex (or a
/// `singleton!`) and calls `reset`; defining it needs no `unsafe`, and it is never used here.
#[cfg(feature = "solvers")]
#[used]
static mut PSO_SLOT: baornn_core::Pso<7, 100> = baornn_core::Pso::unseeded();

#[cfg(not(feature = "solvers"))]
fn solvers() -> f64 {
    0.0
}

/// Keeps [`exercise`] in the executable: there is no `main` to reach it from, and a named
/// entry symbol would need `#[no_mangle]`, which `unsafe_code` forbids. `build.rs` turns off
/// the linker's section GC so that it keeps it too.
#[used]
static ROOTS: [fn() -> f64; 2] = [exercise, solvers];

#[panic_handler]
fn panic(_: &PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
