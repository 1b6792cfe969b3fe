//! Every solver's tick, and the whole tracking loop, make no heap allocation once the solver
//! is built: 10^4 ticks of each (BAORNN, PSO with MATLAB's defaults, DLS, and `track` with a
//! no-op callback) under a counting global allocator, which must count zero.
//!
//! The ticks run along the paper's circle, so the searches do real work: a path that only
//! allocates when, say, PSO's stall rule fires or DLS's active set changes would be taken.

use baornn_alloc_check::CountingAllocator;
use baornn_core::prelude::*;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const TICKS: usize = 10_000;

/// Allocations made by `ticks` ticks of `solver` along the circle from home (restarted every
/// 20 s, as a long-running controller would be), counting from after construction.
fn allocations_over_ticks<O: Objective<7>, S: TrackingSolver<7, O>>(
    problem: &TrackingProblem<7, O>,
    solver: &mut S,
) -> u64 {
    // The tool pointing down: the position task ignores it, the pose task needs it.
    let down =
        nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::PI);
    let circle = WithRotation::new(Circle::paper(), down).unwrap();
    let home = problem.robot().home();
    let mut state = home;
    // Fed forward, as `track` does: it shapes the tick only with acceleration limits.
    let mut velocity = Motion::<7>::REST;
    let mut checksum = 0.0;
    let before = CountingAllocator::allocations();
    for k in 0..TICKS {
        let tick_in_run = k % 2000;
        if tick_in_run == 0 {
            state = home;
            velocity = Motion::REST;
        }
        let t = (tick_in_run + 1) as f64 * problem.ts();
        let target = Target {
            position: circle.position(t),
            rotation: circle.rotation(t),
            velocity: nalgebra::Vector3::zeros(),
        };
        let out = solver
            .tick_from(problem, &state, &velocity, &target)
            .unwrap();
        state = out.state;
        velocity = Motion::new(out.joint_velocities, out.base_command);
        checksum += out.objective;
    }
    let allocations = CountingAllocator::allocations() - before;
    assert!(checksum.is_finite());
    allocations
}

#[test]
fn counter_sees_allocations() {
    // Without this the zero below could come from an allocator that is not installed.
    let before = CountingAllocator::allocations();
    let v = std::hint::black_box(vec![1u8; 64]);
    assert_eq!(CountingAllocator::allocations() - before, 1);
    drop(v);
}

#[test]
fn pose_task_ticks_do_not_allocate() {
    let objective = TaskObjective::<7>::pose()
        .with_posture([0.0, 1.3, -1.7, -0.3, -2.2, -0.4, 0.6], 0.05)
        .unwrap();
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_objective(objective);
    let mut dls = Dls::<7>::new(DlsParams {
        iterations: 2,
        ..DlsParams::default()
    })
    .unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut dls), 0);
    let mut baornn = Baornn::<7>::new(BaornnParams::paper(), 1).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut baornn), 0);
}

#[test]
fn baornn_ticks_do_not_allocate() {
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let mut solver = Baornn::<7>::new(BaornnParams::paper(), 1).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut solver), 0);
    let mut solver = Baornn::<7>::new(
        BaornnParams {
            iterations: 16,
            ..BaornnParams::paper()
        },
        2,
    )
    .unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut solver), 0);
}

#[test]
fn pso_ticks_do_not_allocate() {
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    // Boxed before counting starts: the swarm is 34 KB, more than a test thread should
    // carry on its stack, and building it is not a tick.
    let mut solver = Box::new(Pso::<7, 100>::new(PsoParams::default(), 3).unwrap());
    assert_eq!(allocations_over_ticks(&problem, solver.as_mut()), 0);
}

#[test]
fn dls_ticks_do_not_allocate() {
    // With joint velocity limits too: the active set then has bounds to hit every tick.
    for velocity_limits in [false, true] {
        let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01)
            .unwrap()
            .with_joint_velocity_limits(velocity_limits);
        let mut solver = Dls::<7>::new(DlsParams::default()).unwrap();
        assert_eq!(allocations_over_ticks(&problem, &mut solver), 0);
    }
}

#[test]
fn track_does_not_allocate() {
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let options = TrackingOptions {
        duration: TICKS as f64 * problem.ts(),
        ..TrackingOptions::default()
    };
    for trajectory in PaperTrajectory::all() {
        let mut solver = Baornn::<7>::new(BaornnParams::paper(), 4).unwrap();
        let home = problem.robot().home();
        let before = CountingAllocator::allocations();
        let summary = track(&problem, &mut solver, &trajectory, &home, &options, |_| {}).unwrap();
        let allocations = CountingAllocator::allocations() - before;
        assert_eq!(summary.ticks, TICKS);
        assert_eq!(allocations, 0, "{}", trajectory.name());
    }
}

#[test]
fn ticks_with_a_clearance_constraint_do_not_allocate() {
    // A pillar the arm sweeps over on the circle and a floor: the admissibility tests reject
    // candidates, and DLS backs off.
    let constraint = baornn_alloc_check::pillar_and_floor();
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_clearance(constraint)
        .unwrap();
    let mut baornn = Baornn::<7>::new(
        BaornnParams {
            iterations: 8,
            ..BaornnParams::paper()
        },
        5,
    )
    .unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut baornn), 0);
    // A small swarm: every particle is tested each iteration, and MATLAB's defaults make
    // 10^4 such ticks take minutes in a dev build.
    let params = PsoParams {
        swarm_size: Some(20),
        max_iterations: Some(10),
        ..PsoParams::default()
    };
    let mut pso = Pso::<7, 20>::new(params, 6).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut pso), 0);
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut dls), 0);
}

#[test]
fn ticks_with_acceleration_limits_do_not_allocate() {
    let limits = AccelerationLimits::uniform(2.0, 5.0).unwrap();
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_acceleration_limits(limits)
        .unwrap();
    let mut baornn = Baornn::<7>::new(BaornnParams::default(), 1).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut baornn), 0);
    // A small swarm: the limits change the box and the valuation, not the swarm's size.
    let params = PsoParams {
        swarm_size: Some(10),
        max_iterations: Some(5),
        ..PsoParams::default()
    };
    let mut pso = Pso::<7, 10>::new(params, 1).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut pso), 0);
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    assert_eq!(allocations_over_ticks(&problem, &mut dls), 0);
}
