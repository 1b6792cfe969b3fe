//! One tick of each solver at a realistic tracking state: `baornn/iteration`,
//! `baornn/iteration_pose`, `baornn/tick_paper`, `pso/tick_default`, `dls/tick` and
//! `dls/tick_pose`; the same BAORNN iteration and DLS tick with a clearance constraint,
//! `baornn/iteration_obstacles` and `dls/tick_obstacles` (the pillar of baornn-core's
//! `tests/clearance.rs` and a floor, margin 5 cm); and one objective evaluation, `objective/position` and `objective/pose`
//! (target: a pose objective costs at most 1.5× a position objective).
//!
//! Every tick is the next tick of a run along the paper's circle, started 2 s in (after the
//! start-up transient, see [`SteadyTracker`]), so the state, the target and hence the work
//! of a tick are those of real tracking. Targets: `baornn/iteration` ≤ 250 ns.
//! Run with `cargo bench -p baornn-benches --bench solvers` (`BAORNN_BENCH_CLOCK=cpu` for
//! on-CPU time).

use baornn_benches::clock::{criterion, BenchClock, ClockKind, Stopwatch};
use baornn_benches::setup::{obstacle_problem, paper_problem, SolverConfig, SteadyTracker, SEED};
use baornn_core::prelude::*;
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Rotation3, Vector3};

/// Iterations of the tick `baornn/iteration` divides: enough that the per-tick work
/// (input checks, the feasible set, the start's objective) is 1 % of the figure.
const ITERATIONS_PER_TICK: u32 = 100;

fn circle() -> PaperTrajectory {
    PaperTrajectory::Circle(Circle::paper())
}

/// The paper's circle with the tool pointing down.
fn circle_down() -> WithRotation<Circle> {
    let down = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    WithRotation::new(Circle::paper(), down).unwrap()
}

fn pose_problem() -> TrackingProblem<7, TaskObjective<7>> {
    paper_problem().with_objective(TaskObjective::pose())
}

/// One evaluation of the objective, over the states and targets of a tracked circle (tool
/// down), so that the work is that of real tracking.
fn objective(c: &mut Criterion<BenchClock>) {
    let problem = pose_problem();
    let path = circle_down();
    let mut samples = Vec::new();
    let mut dls = Dls::<7>::new(DlsParams {
        iterations: 2,
        ..DlsParams::default()
    })
    .unwrap();
    track(
        &problem,
        &mut dls,
        &path,
        &problem.robot().home(),
        &TrackingOptions::default(),
        |r| {
            let target = Target {
                position: r.reference,
                rotation: r.reference_rotation,
                velocity: nalgebra::Vector3::zeros(),
            };
            samples.push((r.state, target));
        },
    )
    .unwrap();
    let position = paper_problem();
    let mut group = c.benchmark_group("objective");
    let mut k = 0;
    group.bench_function("position", |b| {
        b.iter(|| {
            k = (k + 1) % samples.len();
            let (s, t) = std::hint::black_box(&samples[k]);
            position.value(t, s, s)
        })
    });
    group.bench_function("pose", |b| {
        b.iter(|| {
            k = (k + 1) % samples.len();
            let (s, t) = std::hint::black_box(&samples[k]);
            problem.value(t, s, s)
        })
    });
    group.finish();
}

fn baornn(c: &mut Criterion<BenchClock>) {
    let kind = ClockKind::from_env();
    let params = |iterations| BaornnParams {
        iterations,
        ..BaornnParams::paper()
    };
    let mut group = c.benchmark_group("baornn");

    let solver = Baornn::<7>::new(params(ITERATIONS_PER_TICK), SEED).unwrap();
    let mut tracker = SteadyTracker::new(paper_problem(), solver, &circle(), 2.0);
    group.bench_function("iteration", |b| {
        b.iter_custom(|ticks| {
            let clock = Stopwatch::start(kind);
            for _ in 0..ticks {
                std::hint::black_box(tracker.tick());
            }
            clock.elapsed() / ITERATIONS_PER_TICK
        })
    });

    let solver = Baornn::<7>::new(params(ITERATIONS_PER_TICK), SEED).unwrap();
    let mut tracker = SteadyTracker::new(pose_problem(), solver, &circle_down(), 2.0);
    group.bench_function("iteration_pose", |b| {
        b.iter_custom(|ticks| {
            let clock = Stopwatch::start(kind);
            for _ in 0..ticks {
                std::hint::black_box(tracker.tick());
            }
            clock.elapsed() / ITERATIONS_PER_TICK
        })
    });

    let solver = Baornn::<7>::new(params(ITERATIONS_PER_TICK), SEED).unwrap();
    let mut tracker = SteadyTracker::new(obstacle_problem(), solver, &circle(), 2.0);
    group.bench_function("iteration_obstacles", |b| {
        b.iter_custom(|ticks| {
            let clock = Stopwatch::start(kind);
            for _ in 0..ticks {
                std::hint::black_box(tracker.tick());
            }
            clock.elapsed() / ITERATIONS_PER_TICK
        })
    });

    let solver = Baornn::<7>::new(BaornnParams::paper(), SEED).unwrap();
    let mut tracker = SteadyTracker::new(paper_problem(), solver, &circle(), 2.0);
    group.bench_function("tick_paper", |b| b.iter(|| tracker.tick()));
    group.finish();
}

fn pso(c: &mut Criterion<BenchClock>) {
    let solver = SolverConfig::PSO_DEFAULT.build(SEED);
    let mut tracker = SteadyTracker::new(paper_problem(), solver, &circle(), 2.0);
    let mut group = c.benchmark_group("pso");
    // About 0.3 ms a tick: 20 samples fit in the default 3 s.
    group.sample_size(20);
    group.bench_function("tick_default", |b| b.iter(|| tracker.tick()));
    group.finish();
}

fn dls(c: &mut Criterion<BenchClock>) {
    let solver = Dls::<7>::new(DlsParams::default()).unwrap();
    let mut tracker = SteadyTracker::new(paper_problem(), solver, &circle(), 2.0);
    let mut group = c.benchmark_group("dls");
    group.bench_function("tick", |b| b.iter(|| tracker.tick()));
    let solver = Dls::<7>::new(DlsParams::default()).unwrap();
    let mut tracker = SteadyTracker::new(pose_problem(), solver, &circle_down(), 2.0);
    group.bench_function("tick_pose", |b| b.iter(|| tracker.tick()));
    let solver = Dls::<7>::new(DlsParams::default()).unwrap();
    let mut tracker = SteadyTracker::new(obstacle_problem(), solver, &circle(), 2.0);
    group.bench_function("tick_obstacles", |b| b.iter(|| tracker.tick()));
    group.finish();
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = objective, baornn, pso, dls
}
criterion_main!(benches);
