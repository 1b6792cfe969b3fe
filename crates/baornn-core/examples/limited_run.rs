//! One run of a solver along a paper path with acceleration limits, printing the settled
//! error, the longest stretch of ticks whose tip lost ground, and which joints sat on a
//! position limit meanwhile (the DLS stall of issue 21 shows up here).
//! `cargo run -p baornn-core --example limited_run -- [dls|baornn|pso] [path] [a_joint] [a_wheel]`
use baornn_core::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let solver = args.get(1).map_or("dls", String::as_str);
    let path = match args.get(2).map(String::as_str) {
        Some("rectangle") => PaperTrajectory::Rectangle(Rectangle::paper()),
        Some("rhodonea") => PaperTrajectory::Rhodonea(Rhodonea::paper()),
        _ => PaperTrajectory::Circle(Circle::paper()),
    };
    let a: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let alpha: f64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(20.0);
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(a, alpha).unwrap())
        .unwrap();
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    let mut baornn = Baornn::new(BaornnParams::default(), 0).unwrap();
    let mut pso = Pso::<7, 100>::new(PsoParams::default(), 0).unwrap();
    let s: &mut dyn TrackingSolver<7> = match solver {
        "baornn" => &mut baornn,
        "pso" => &mut pso,
        _ => &mut dls,
    };
    let joints = problem.robot().arm().joints().to_vec();
    let mut worst = 0.0f64;
    let mut pinned = [0usize; 7];
    let mut improved = 0usize;
    let summary = track(
        &problem,
        s,
        &path,
        &problem.robot().home(),
        &TrackingOptions::default(),
        |r| {
            worst = worst.max(r.position_error);
            if r.status.exit == ExitReason::Improved {
                improved += 1;
            }
            for (j, joint) in joints.iter().enumerate() {
                let q = r.state.q[j];
                if (q - joint.lower).abs() < 1e-6 || (q - joint.upper).abs() < 1e-6 {
                    pinned[j] += 1;
                }
            }
            if r.tick % 100 == 99 || (r.t > 19.0 && r.tick % 10 == 0) {
                println!(
                    "t={:5.2} err={:.4} q={:?} {:?} {:?}",
                    r.t,
                    r.position_error,
                    r.state.q.map(|v| (v * 100.0).round() / 100.0),
                    r.status.exit,
                    r.base_command
                );
            }
        },
    )
    .unwrap();
    println!(
        "{solver} a={a} alpha={alpha}: settled mean {:.3} mm, max {:.1} mm, improved {improved}, ticks on a position limit per joint {pinned:?}",
        summary.metrics.settled.mean_position_error * 1e3,
        worst * 1e3
    );
}
