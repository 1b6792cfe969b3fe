//! Every base kind tracks the paper's three paths with every solver: a fixed-base iiwa14 (the
//! paths turned into the vertical plane in front of it, since a 1 m horizontal loop around
//! it would need 360° of joint 1) and the iiwa14 on an omnidirectional base (the paths as
//! they are); and the iiwa14 on a rail along x tracks the paper's circle with every solver,
//! its carriage never leaving the rail.

use baornn_core::prelude::*;
use baornn_core::{TrackingSummary, Transformed};
use mm_kinematics::{Base, BaseCommand, OmniBase, RailBase, RigidTransform};
use nalgebra::{Matrix3, Vector3};

fn fixed_arm() -> MobileManipulator<7> {
    MobileManipulator::with_base(Base::Fixed, RigidTransform::IDENTITY, iiwa14_chain()).unwrap()
}

fn omni_arm() -> MobileManipulator<7> {
    let base = OmniBase::new(1.0, 1.0, 2.0).unwrap();
    let mount = RigidTransform::from_xyz_rpy([0.0, 0.0, 0.4], [0.0; 3]);
    MobileManipulator::with_base(Base::Omni(base), mount, iiwa14_chain()).unwrap()
}

/// The paper's path about its centre (1, 0, 1) turned x → y, y → z, z → x and centred at
/// (0.5, 0, 0.35) m, within 0.8 m of the fixed arm's shoulder.
fn in_front_of_fixed_arm(path: PaperTrajectory) -> Transformed<PaperTrajectory> {
    let turn = Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    Transformed::new(
        path,
        Vector3::new(1.0, 0.0, 1.0),
        turn,
        Vector3::new(0.5, 0.0, 0.35),
    )
    .unwrap()
}

/// A fixed-base start near the moved paths: elbow bent, tool forward.
fn fixed_start(robot: &MobileManipulator<7>) -> RobotState<7> {
    let mut s = robot.home();
    s.q = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];
    s
}

fn run<T: Trajectory>(
    problem: &TrackingProblem<7>,
    solver: &mut dyn TrackingSolver<7>,
    path: &T,
    start: &RobotState<7>,
) -> TrackingSummary<7> {
    let base_start = start.cart;
    let fixed = !problem.robot().base().moves();
    track(
        problem,
        solver,
        path,
        start,
        &TrackingOptions::default(),
        |r| {
            if fixed {
                assert_eq!(r.state.cart, base_start, "a fixed base moved");
            }
        },
    )
    .unwrap()
}

fn solvers(seed: u64) -> Vec<(Box<dyn TrackingSolver<7>>, f64)> {
    // (solver, bound on the settled mean g in metres). The paper's 7.4 mm at one BAORNN
    // iteration per tick is for the paper's robot; here BAORNN runs 8 iterations a tick and
    // must stay within 2 mm, PSO (a small budget, to keep the test short) within 5 mm and
    // DLS within 0.1 mm.
    vec![
        (
            Box::new(
                Baornn::new(
                    BaornnParams {
                        iterations: 8,
                        ..BaornnParams::paper()
                    },
                    seed,
                )
                .unwrap(),
            ),
            2e-3,
        ),
        (
            Box::new(
                Pso::<7, 20>::new(
                    PsoParams {
                        swarm_size: Some(20),
                        max_iterations: Some(20),
                        ..PsoParams::default()
                    },
                    seed,
                )
                .unwrap(),
            ),
            0.005,
        ),
        (Box::new(Dls::new(DlsParams::default()).unwrap()), 1e-4),
    ]
}

#[test]
fn a_fixed_base_arm_tracks_the_three_paths_with_every_solver() {
    let problem = TrackingProblem::paper(fixed_arm(), 0.01).unwrap();
    let start = fixed_start(problem.robot());
    for path in PaperTrajectory::all() {
        let moved = in_front_of_fixed_arm(path);
        for (mut solver, bound) in solvers(3) {
            let s = run(&problem, solver.as_mut(), &moved, &start);
            let g = s.metrics.settled.mean_position_error;
            println!(
                "fixed {} {}: settled mean g {g:.3e} m",
                path.name(),
                solver.name()
            );
            assert!(
                g <= bound,
                "fixed {} {}: {g} > {bound}",
                path.name(),
                solver.name()
            );
        }
    }
}

#[test]
fn an_omnidirectional_base_tracks_the_three_paths_with_every_solver() {
    let problem = TrackingProblem::paper(omni_arm(), 0.01).unwrap();
    let start = problem.robot().home();
    for path in PaperTrajectory::all() {
        for (mut solver, bound) in solvers(4) {
            let s = run(&problem, solver.as_mut(), &path, &start);
            let g = s.metrics.settled.mean_position_error;
            println!(
                "omni {} {}: settled mean g {g:.3e} m",
                path.name(),
                solver.name()
            );
            assert!(
                g <= bound,
                "omni {} {}: {g} > {bound}",
                path.name(),
                solver.name()
            );
        }
    }
}

/// The carriage-speed limit of the rail test, m/s.
const RAIL_SPEED: f64 = 0.5;

fn rail_arm() -> MobileManipulator<7> {
    let base = RailBase::new(RAIL_SPEED).unwrap();
    let mount = RigidTransform::from_xyz_rpy([0.0, 0.0, 0.4], [0.0; 3]);
    MobileManipulator::with_base(Base::Rail(base), mount, iiwa14_chain()).unwrap()
}

/// The iiwa14 on a rail along x (ψ = 0, the home heading) tracks the paper's circle (x from
/// 0.5 to 1.5 m about (1, 0, 1)) with every solver: every tick the carriage stays on its line
/// (y and ψ unchanged to 1e-12), its commanded speed within v_max = 0.5 m/s, and the pose the
/// exact integral of that speed along x. Measured settled mean g (seed 5): DLS 7.4e-7 m,
/// BAORNN 6.8e-4 m, PSO 1.3e-4 m; the bounds are those of the other bases (DLS 0.1 mm,
/// BAORNN 2 mm, PSO 5 mm). The carriage travels about 1 m along x (from -0.42..-0.29 to
/// 0.59..0.63 m); the test asks for more than 0.3 m.
#[test]
fn a_rail_base_tracks_the_paper_circle_on_its_line_with_every_solver() {
    let problem = TrackingProblem::paper(rail_arm(), 0.01).unwrap();
    let start = problem.robot().home();
    let path = PaperTrajectory::Circle(Circle::paper());
    for (mut solver, bound) in solvers(5) {
        let (mut x_min, mut x_max) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut previous = start.cart;
        let s = track(
            &problem,
            solver.as_mut(),
            &path,
            &start,
            &TrackingOptions::default(),
            |r| {
                let cart = r.state.cart;
                assert!(
                    (cart.y - start.cart.y).abs() <= 1e-12
                        && (cart.psi - start.cart.psi).abs() <= 1e-12,
                    "tick {}: the carriage left its rail: {cart:?}",
                    r.tick
                );
                let BaseCommand::Rail(v) = r.base_command else {
                    panic!("tick {}: {:?} from a rail", r.tick, r.base_command);
                };
                assert!(
                    v.abs() <= RAIL_SPEED * (1.0 + 1e-12),
                    "tick {}: v = {v}",
                    r.tick
                );
                assert!(
                    (cart.x - previous.x - v * 0.01).abs() <= 1e-12,
                    "tick {}: moved {} at v = {v}",
                    r.tick,
                    cart.x - previous.x
                );
                previous = cart;
                x_min = x_min.min(cart.x);
                x_max = x_max.max(cart.x);
            },
        )
        .unwrap();
        let g = s.metrics.settled.mean_position_error;
        println!(
            "rail circle {}: settled mean g {g:.3e} m, carriage x in [{x_min:.3}, {x_max:.3}] m",
            solver.name()
        );
        assert!(g <= bound, "rail circle {}: {g} > {bound}", solver.name());
        assert!(
            x_max - x_min > 0.3,
            "{}: the carriage hardly moved",
            solver.name()
        );
    }
}
