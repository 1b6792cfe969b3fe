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

use mm_kinematics::{iiwa14, CartPose, RobotState, WheelSpeeds};

/// Forward kinematics of the built-in robot and one cart tick, on inputs the optimiser cannot
/// see through.
fn exercise() -> f64 {
    let robot = iiwa14::<7>();
    let mut state: RobotState<7> = black_box(robot.home());
    state.q = black_box([0.1, -0.4, 0.3, 1.2, -0.2, 0.5, 0.0]);
    let tip = robot.forward(&state);
    let wheels = black_box(WheelSpeeds {
        left: 2.0,
        right: 3.0,
    });
    let pose = robot
        .cart()
        .integrate(black_box(CartPose::default()), wheels, 0.01);
    let back = robot
        .cart()
        .wheel_speeds_between(CartPose::default(), pose, 0.01);
    tip.x + tip.y + tip.z + pose.x + back.left
}

/// One tick of each solver on the paper's circle, from home, and a DLS tick of the pose
/// task (its 6 × 6 algebra included).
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
    if let Ok(mut pso) = Pso::<7, 100>::new(PsoParams::default(), black_box(42)) {
        if let Ok(out) = pso.tick(&problem, &start, &target.into()) {
            total += out.objective;
        }
    }
    let pose = problem.clone().with_objective(TaskObjective::<7>::pose());
    let goal = Target {
        position: target,
        // The tip's own orientation at home: a rotation without naming nalgebra here.
        rotation: Some(problem.robot().forward_rotation(&black_box(start)).1),
    };
    if let Ok(mut dls) = Dls::<7>::new(DlsParams::default()) {
        if let Ok(out) = dls.tick(&pose, &start, &goal) {
            total += out.objective;
        }
    }
    total
}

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
