//! Runs the paper's experiment (three trajectories, BAORNN paper preset) over several seeds
//! and prints Table 1 figures. `cargo run --release -p baornn-core --example paper_experiment -- [seeds] [iterations] [scaling]`
use baornn_core::prelude::*;
use baornn_core::IterationScaling;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let iterations: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let scaling = match args.get(3).map(String::as_str) {
        Some("inverse") => IterationScaling::Inverse,
        Some("none") => IterationScaling::None,
        _ => IterationScaling::InverseSqrt,
    };
    let velocity_limits = args.get(4).map(String::as_str) == Some("vlim");
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_joint_velocity_limits(velocity_limits);
    for traj in PaperTrajectory::all() {
        let (mut all, mut settled, mut evals) = (0.0, 0.0, 0.0);
        let start = std::time::Instant::now();
        for seed in 0..seeds {
            let params = BaornnParams {
                iterations,
                iteration_scaling: scaling,
                ..BaornnParams::paper()
            };
            let mut baornn = Baornn::new(params, seed).unwrap();
            let mut pso = Pso::<7, 100>::new(PsoParams::default(), seed).unwrap();
            let mut dls = Dls::<7>::new(DlsParams {
                iterations,
                ..DlsParams::default()
            })
            .unwrap();
            let solver: &mut dyn TrackingSolver<7> = match std::env::var("SOLVER").as_deref() {
                Ok("pso") => &mut pso,
                Ok("dls") => &mut dls,
                _ => &mut baornn,
            };
            let s = track(
                &problem,
                solver,
                &traj,
                &problem.robot().home(),
                &TrackingOptions::default(),
                |_| {},
            )
            .unwrap();
            all += s.metrics.all.mean_position_error;
            settled += s.metrics.settled.mean_position_error;
            evals += s.metrics.evaluations_per_tick;
        }
        let n = seeds as f64;
        println!(
            "{:10} n={iterations:3} all={:.6} settled={:.6} evals/tick={:.1} wall/run={:.3} ms",
            traj.name(),
            all / n,
            settled / n,
            evals / n,
            start.elapsed().as_secs_f64() * 1e3 / n
        );
    }
}
