//! The worked example of `docs/extending.md`, "An objective": an objective defined outside
//! the crates, plugged into a problem with `TrackingProblem::with_objective` and solved by
//! DLS, BAORNN and PSO with nothing else changed.
//!
//! The objective is a tool centre point: the point `offset` (in the flange frame) is to
//! follow the reference, not the flange. The runs check that each solver puts that point on
//! the reference and the flange `offset` away from it, and that the default problem, which
//! scores the flange, does not: a solver that ignored the custom objective would fail.

use baornn_core::prelude::*;
use baornn_core::TaskRows;
use mm_kinematics::PoseJacobian;
use nalgebra::{Matrix6, Vector6};

/// g = ‖x_r − (F(Θ) + R(Θ)·offset)‖, metres: the distance of a tool point, fixed in the
/// flange frame, from the reference.
#[derive(Clone, Copy, Debug)]
struct ToolPoint {
    /// The tool point in the flange frame, metres.
    offset: Vector3<f64>,
}

impl ToolPoint {
    /// The tool point in the world at `state`.
    fn point<const N: usize>(
        &self,
        robot: &MobileManipulator<N>,
        state: &RobotState<N>,
    ) -> Vector3<f64> {
        let flange = robot.forward_pose(state);
        flange.translation.vector + flange.rotation * self.offset
    }
}

/// The scalar value: all BAORNN and PSO need.
impl<const N: usize> Objective<N> for ToolPoint {
    fn value(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        _from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> f64 {
        (target.position - self.point(robot, state)).norm()
    }
}

/// The least-squares form, for DLS: three rows, x_r − p, whose Jacobian is the tool point's
/// velocity v + ω × (R·offset) = [I, −[R·offset]×]·J6.
impl<const N: usize> Residual<N> for ToolPoint {
    fn task_rows(&self, pose: &PoseJacobian<N>, target: &Target) -> TaskRows {
        let arm = pose.rotation * self.offset;
        let e = target.position - (pose.position + arm);
        let mut select = Matrix6::zeros();
        select.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
        select
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-arm.cross_matrix()));
        TaskRows {
            rows: 3,
            error: Vector6::new(e.x, e.y, e.z, 0.0, 0.0, 0.0),
            select,
            rotation_weight: 0.0,
        }
    }
}

/// 15 cm along the flange's z axis: a gripper's fingertips.
const TOOL: ToolPoint = ToolPoint {
    offset: Vector3::new(0.0, 0.0, 0.15),
};

const OPTIONS: TrackingOptions = TrackingOptions {
    duration: 3.0,
    settle_time: 1.5,
};

/// What a run along the paper's circle did.
struct Run {
    /// Settled mean distance of the tool point from the reference, metres.
    tool: f64,
    /// Settled mean distance of the flange from the reference, metres.
    flange: f64,
    /// Largest gap, over the ticks, between the record's `value` (the problem's objective)
    /// and the tool point's distance.
    task_value_gap: f64,
    /// Largest gap between the record's `objective` (the flange's distance, what the
    /// metrics report whatever the objective) and the flange's distance.
    position_error_gap: f64,
}

fn run<O: Objective<7>, S: TrackingSolver<7, O>>(
    problem: &TrackingProblem<7, O>,
    solver: &mut S,
) -> Run {
    let robot = problem.robot();
    let (mut tool, mut flange, mut n) = (0.0, 0.0, 0);
    let (mut task_value_gap, mut position_error_gap) = (0.0f64, 0.0f64);
    track(
        problem,
        solver,
        &Circle::paper(),
        &robot.home(),
        &OPTIONS,
        |r| {
            let t = (r.reference - TOOL.point(robot, &r.state)).norm();
            let f = (r.reference - robot.forward(&r.state)).norm();
            task_value_gap = task_value_gap.max((r.task_value - t).abs());
            position_error_gap = position_error_gap.max((r.position_error - f).abs());
            if r.t >= OPTIONS.settle_time - 1e-9 {
                tool += t;
                flange += f;
                n += 1;
            }
        },
    )
    .unwrap();
    Run {
        tool: tool / n as f64,
        flange: flange / n as f64,
        task_value_gap,
        position_error_gap,
    }
}

fn dls() -> Dls<7> {
    Dls::new(DlsParams {
        iterations: 2,
        ..DlsParams::default()
    })
    .unwrap()
}

fn baornn() -> Baornn<7> {
    Baornn::new(BaornnParams::paper(), 1).unwrap()
}

fn pso() -> Pso<7, 100> {
    Pso::new(PsoParams::default(), 1).unwrap()
}

/// Each solver, on the problem with the tool point objective: the tool point within `tol`
/// of the reference, the flange about the offset away, and each tick's recorded `value` the
/// tool point's distance (its `objective` stays the flange's).
fn check_tool_point<S: TrackingSolver<7, ToolPoint>>(name: &str, mut solver: S, tol: f64) {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_objective(TOOL);
    let r = run(&problem, &mut solver);
    let (tool, flange) = (r.tool, r.flange);
    println!("{name}: tool point {tool:.2e} m, flange {flange:.4} m off the reference");
    assert!(tool < tol, "{name}: tool point {tool} m off the reference");
    assert!(
        (flange - 0.15).abs() < 0.15 * 0.1 + tol,
        "{name}: flange {flange} m off the reference, not the tool offset"
    );
    assert!(
        r.task_value_gap < 1e-12,
        "{name}: recorded value off by {}",
        r.task_value_gap
    );
    assert!(
        r.position_error_gap < 1e-12,
        "{name}: recorded g off by {}",
        r.position_error_gap
    );
}

#[test]
fn dls_tracks_with_the_tool_point() {
    check_tool_point("DLS", dls(), 1e-3);
}

#[test]
fn baornn_tracks_with_the_tool_point() {
    check_tool_point("BAORNN", baornn(), 2e-2);
}

#[test]
fn pso_tracks_with_the_tool_point() {
    check_tool_point("PSO", pso(), 2e-2);
}

/// The contrast: the default problem puts the flange on the reference, so the tool point is
/// the offset away. The checks above would fail for a solver that scored the flange.
#[test]
fn the_default_objective_misses_the_tool_point() {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
    let Run { tool, flange, .. } = run(&problem, &mut dls());
    assert!(flange < 1e-3, "DLS flange {flange} m off the reference");
    assert!(
        tool > 0.1,
        "tool point {tool} m off under the default objective"
    );
}
