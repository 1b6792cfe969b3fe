//! The tables of `BENCHMARKS.md`: each bench's time (read from criterion's results) beside
//! the accuracy of the very run it timed (computed here by the same code, same seed), and
//! the ratios and the scaling fit.
//!
//! `cargo run --release -p baornn-benches --example report -- [--criterion DIR]`
//!
//! It reads the criterion baselines `wall` and `cpu`, which these commands save:
//!
//! ```text
//! cargo bench -p baornn-benches --bench fk --bench solvers --bench track --bench pso_argmin \
//!     --bench scaling --bench frontier -- --save-baseline wall
//! BAORNN_BENCH_CLOCK=cpu cargo bench -p baornn-benches --bench solvers --bench track \
//!     --bench pso_argmin --bench scaling --bench frontier -- --save-baseline cpu
//! ```
//!
//! (The bench targets are named because `--save-baseline` is criterion's: the library's own
//! test harness, which a bare `cargo bench -p baornn-benches` also runs, rejects it. `fk`
//! measures wall time only, so it is left out of the `cpu` pass.)
//!
//! A figure whose bench has not been run prints as "—". Times are criterion's median.

use std::path::{Path, PathBuf};

use baornn_benches::setup::{frontier_configs, paper_problem, run_track, track_configs, SEED};
use baornn_benches::stats::linear_fit;
use baornn_core::prelude::*;
use baornn_core::IterationScaling;

/// The paper's MATLAB times for one 20 s BAORNN run: circle, rectangle, rhodonea.
const PAPER_MATLAB_S: [(&str, f64); 3] = [("circle", 4.9), ("rectangle", 4.05), ("rhodonea", 3.26)];

/// Criterion's results directory.
struct Results {
    dir: PathBuf,
}

impl Results {
    /// Median of `id` in `baseline`, ns.
    fn median(&self, id: &str, baseline: &str) -> Option<f64> {
        let path = self.dir.join(id).join(baseline).join("estimates.json");
        let text = std::fs::read_to_string(path).ok()?;
        let v: serde_json::Value = serde_json::from_str(&text).ok()?;
        v["median"]["point_estimate"].as_f64()
    }

    fn wall(&self, id: &str) -> Option<f64> {
        self.median(id, "wall")
    }

    fn cpu(&self, id: &str) -> Option<f64> {
        self.median(id, "cpu")
    }
}

/// A time in ns with a unit that suits it.
fn time(ns: Option<f64>) -> String {
    match ns {
        None => "—".into(),
        Some(ns) if ns < 1e3 => format!("{ns:.0} ns"),
        Some(ns) if ns < 1e6 => format!("{:.2} µs", ns / 1e3),
        Some(ns) if ns < 1e9 => format!("{:.3} ms", ns / 1e6),
        Some(ns) => format!("{:.3} s", ns / 1e9),
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) => format!("{:.1}×", a / b),
        _ => "—".into(),
    }
}

fn default_criterion_dir() -> PathBuf {
    // target/release/examples/report → target/criterion
    let exe = std::env::current_exe().expect("the running executable");
    let target = exe
        .ancestors()
        .nth(3)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("target"));
    target.join("criterion")
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut dir = default_criterion_dir();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--criterion" => dir = PathBuf::from(args.next().expect("--criterion DIR")),
            other => panic!("unknown argument {other}: [--criterion DIR]"),
        }
    }
    let r = Results { dir };
    println!("Criterion results: {}\n", r.dir.display());
    let problem = paper_problem();

    // Whole runs: time and accuracy.
    println!("### Whole 20 s runs (`track`)\n");
    println!(
        "| bench id | time (wall) | time (on-CPU) | settled mean g | mean g, all ticks | \
         settled max g | evaluations / tick |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for trajectory in PaperTrajectory::all() {
        for config in track_configs() {
            let id = format!("track/{}_{}", trajectory.name(), config.track_name());
            let mut solver = config.build(SEED);
            let m = run_track(&problem, &mut solver, &trajectory).metrics;
            println!(
                "| `{id}` | {} | {} | {:.3} mm | {:.3} mm | {:.3} mm | {:.1} |",
                time(r.wall(&id)),
                time(r.cpu(&id)),
                m.settled.mean_position_error * 1e3,
                m.all.mean_position_error * 1e3,
                m.settled.max_position_error * 1e3,
                m.evaluations_per_tick
            );
        }
    }

    println!("\n### BAORNN against PSO and the paper's MATLAB, per trajectory\n");
    println!(
        "| trajectory | BAORNN (wall) | PSO (wall) | PSO / BAORNN (wall) | PSO / BAORNN \
         (on-CPU) | paper MATLAB, BAORNN | MATLAB / ours (wall) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (name, matlab_s) in PAPER_MATLAB_S {
        let b = format!("track/{name}_baornn_paper");
        let p = format!("track/{name}_pso");
        println!(
            "| {name} | {} | {} | {} | {} | {matlab_s} s | {} |",
            time(r.wall(&b)),
            time(r.wall(&p)),
            ratio(r.wall(&p), r.wall(&b)),
            ratio(r.cpu(&p), r.cpu(&b)),
            ratio(Some(matlab_s * 1e9), r.wall(&b))
        );
    }

    println!("\n### Ours against the reference crates\n");
    println!("| comparison | ours (wall) | theirs (wall) | theirs / ours (wall) | ours (on-CPU) | theirs (on-CPU) | theirs / ours (on-CPU) |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (what, ours, theirs) in [
        (
            "FK, iiwa14 on the cart: `fk/iiwa14_cart` vs `fk/k_crate`",
            "fk/iiwa14_cart",
            "fk/k_crate",
        ),
        (
            "PSO tick, 100 particles × 30 iterations: `pso/ours_same_budget` vs `pso/argmin`",
            "pso/ours_same_budget",
            "pso/argmin",
        ),
    ] {
        println!(
            "| {what} | {} | {} | {} | {} | {} | {} |",
            time(r.wall(ours)),
            time(r.wall(theirs)),
            ratio(r.wall(theirs), r.wall(ours)),
            time(r.cpu(ours)),
            time(r.cpu(theirs)),
            ratio(r.cpu(theirs), r.cpu(ours))
        );
    }

    println!("\n### Single ticks\n");
    println!("| bench id | wall | on-CPU |");
    println!("|---|---:|---:|");
    for id in [
        "baornn/iteration",
        "baornn/tick_paper",
        "dls/tick",
        "pso/tick_default",
    ] {
        println!("| `{id}` | {} | {} |", time(r.wall(id)), time(r.cpu(id)));
    }

    println!("\n### Scaling with the number of joints (`scaling/baornn_iteration/<m>`)\n");
    println!("| m | wall | on-CPU |");
    println!("|---:|---:|---:|");
    let ms = [3usize, 6, 12, 24, 48];
    let mut fits = Vec::new();
    for m in ms {
        let id = format!("scaling/baornn_iteration/{m}");
        println!("| {m} | {} | {} |", time(r.wall(&id)), time(r.cpu(&id)));
    }
    for (clock, get) in [
        ("wall", Results::wall as fn(&Results, &str) -> Option<f64>),
        ("on-CPU", Results::cpu),
    ] {
        let points: Option<Vec<(f64, f64)>> = ms
            .iter()
            .map(|&m| get(&r, &format!("scaling/baornn_iteration/{m}")).map(|t| (m as f64, t)))
            .collect();
        if let Some(points) = points {
            let f = linear_fit(&points);
            fits.push(format!(
                "{clock}: t(m) ≈ {:.2} ns/joint · m + {:.1} ns, R² = {:.4}",
                f.slope, f.intercept, f.r2
            ));
        }
    }
    println!();
    for f in fits {
        println!("- {f}");
    }

    println!("\n### Budget against accuracy on the circle (`frontier/<solver>/<budget>`)\n");
    println!("| bench id | per tick (wall) | per tick (on-CPU) | settled mean g | mean g, all ticks | evaluations / tick |");
    println!("|---|---:|---:|---:|---:|---:|");
    let circle = PaperTrajectory::Circle(Circle::paper());
    for config in frontier_configs() {
        let id = format!("frontier/{}/{}", config.family(), config.budget());
        let mut solver = config.build(SEED);
        let m = run_track(&problem, &mut solver, &circle).metrics;
        println!(
            "| `{id}` | {} | {} | {:.3} mm | {:.3} mm | {:.1} |",
            time(r.wall(&id)),
            time(r.cpu(&id)),
            m.settled.mean_position_error * 1e3,
            m.all.mean_position_error * 1e3,
            m.evaluations_per_tick
        );
    }

    // The choice of BaornnParams::iteration_scaling (see baornn_core::baornn).
    println!("\n### Step scaling with n iterations a tick: settled mean g, mm (seed {SEED})\n");
    println!("| n | scaling | circle | rectangle | rhodonea |");
    println!("|---:|---|---:|---:|---:|");
    for n in [4u32, 16, 64] {
        for (name, scaling) in [
            ("1/√n (default)", IterationScaling::InverseSqrt),
            ("1/n", IterationScaling::Inverse),
            ("none", IterationScaling::None),
        ] {
            let cells: Vec<String> = PaperTrajectory::all()
                .iter()
                .map(|t| {
                    let params = BaornnParams {
                        iterations: n,
                        iteration_scaling: scaling,
                        ..BaornnParams::paper()
                    };
                    let mut solver = Baornn::<7>::new(params, SEED).expect("valid parameters");
                    let m = run_track(&problem, &mut solver, t).metrics;
                    format!("{:.3}", m.settled.mean_position_error * 1e3)
                })
                .collect();
            println!("| {n} | {name} | {} |", cells.join(" | "));
        }
    }
}
