//! The position task through the pluggable objective costs no bit: the default problem
//! ([`TipPosition`]) and the built-in [`TaskObjective::position`] give the same runs, and
//! both give the recorded figures of the position error computed without the objective
//! layer, for BAORNN's paper preset (Table 1), DLS and PSO.

use baornn_core::prelude::*;

/// (path, BAORNN mean settled g over seeds 0..10, DLS 2-iteration settled g, short PSO all g)
/// as `f64::to_bits`, printed by the same runs. The PSO column also pins PSO's inertia update,
/// neighbourhood draws and random stream (eight xoshiro256+ lanes), so a change to any of
/// them moves it; the BAORNN and DLS columns do not depend on them.
const RECORDED: [(&str, u64, u64, u64); 3] = [
    (
        "circle",
        0x3f7e1930dd928e2e,
        0x3ee70e366734311a,
        0x3fdd450855b5d83b,
    ),
    (
        "rectangle",
        0x3f7c801013fe4a0b,
        0x3e919c2aa409257b,
        0x3fd02d1767734676,
    ),
    (
        "rhodonea",
        0x3f7e3c7ceb269473,
        0x3dea3d983cec21f0,
        0x3fd2c19b22e78636,
    ),
];

fn figures<O: Objective<7> + Residual<7>>(problem: &TrackingProblem<7, O>) -> Vec<[u64; 3]> {
    let opts = TrackingOptions::default();
    let home = problem.robot().home();
    PaperTrajectory::all()
        .iter()
        .map(|traj| {
            let mut sum = 0.0;
            for seed in 0..10 {
                let mut b = Baornn::new(BaornnParams::paper(), seed).unwrap();
                sum += track(problem, &mut b, traj, &home, &opts, |_| {})
                    .unwrap()
                    .metrics
                    .settled
                    .mean_position_error;
            }
            let mut d = Dls::<7>::new(DlsParams {
                iterations: 2,
                ..DlsParams::default()
            })
            .unwrap();
            let dls = track(problem, &mut d, traj, &home, &opts, |_| {}).unwrap();
            let mut p = Pso::<7, 100>::new(
                PsoParams {
                    swarm_size: Some(20),
                    max_iterations: Some(10),
                    ..PsoParams::default()
                },
                3,
            )
            .unwrap();
            let short = TrackingOptions {
                duration: 1.0,
                settle_time: 0.5,
            };
            let pso = track(problem, &mut p, traj, &home, &short, |_| {}).unwrap();
            [
                (sum / 10.0f64).to_bits(),
                dls.metrics.settled.mean_position_error.to_bits(),
                pso.metrics.all.mean_position_error.to_bits(),
            ]
        })
        .collect()
}

#[test]
fn position_task_reproduces_the_recorded_table_bit_for_bit() {
    let default = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let task = default
        .clone()
        .with_objective(TaskObjective::<7>::position());
    let a = figures(&default);
    let b = figures(&task);
    assert_eq!(a, b, "TipPosition and TaskObjective::position differ");
    for ((name, ..), got) in RECORDED.iter().zip(&a) {
        println!("{name}: {:#018x} {:#018x} {:#018x}", got[0], got[1], got[2]);
    }
    for ((name, baornn, dls, pso), got) in RECORDED.iter().zip(&a) {
        assert_eq!(got[0], *baornn, "{name}: BAORNN Table 1 figure moved");
        assert_eq!(got[1], *dls, "{name}: DLS figure moved");
        assert_eq!(got[2], *pso, "{name}: PSO figure moved");
    }
    // The paper_experiment example prints these rounded to 1e-6.
    let circle = f64::from_bits(RECORDED[0].1);
    assert_eq!(format!("{circle:.6}"), "0.007348");
}

#[test]
fn rotation_weight_without_an_orientation_task_changes_nothing() {
    // A rotation weight is ignored by the position task, and so is a target rotation.
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_objective(
            TaskObjective::<7>::position()
                .with_rotation_weight(3.0)
                .unwrap(),
        );
    let plain = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let down = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), 3.0);
    let path = WithRotation::new(Circle::paper(), down).unwrap();
    let opts = TrackingOptions {
        duration: 2.0,
        settle_time: 1.0,
    };
    let home = plain.robot().home();
    let mut a = Baornn::new(BaornnParams::paper(), 9).unwrap();
    let mut b = Baornn::new(BaornnParams::paper(), 9).unwrap();
    let ra = track(&plain, &mut a, &Circle::paper(), &home, &opts, |_| {}).unwrap();
    let rb = track(&problem, &mut b, &path, &home, &opts, |_| {}).unwrap();
    assert_eq!(ra.metrics, rb.metrics);
    assert_eq!(ra.final_state, rb.final_state);
}
