//! Per-tick latency of each solver on a moving target: p50, p99, p99.9 and max.
//!
//! `cargo run --release -p baornn-benches --example latency -- [--ticks N]
//! [--pso-default-ticks N] [--json FILE]`
//!
//! Each configuration tracks the paper's circle from home, restarting every 20 s (2000
//! ticks), and times every `tick` call alone with the monotonic clock. It runs twice with
//! the same seed, so over the same ticks:
//!
//! 1. plain: only the two clock reads around each tick. Its percentiles are the headline,
//!    and the thread's on-CPU time over the pass, per tick, is printed beside the wall mean;
//! 2. flagged: the thread's context-switch counts (`getrusage`) are also read after every
//!    tick, outside the timed window, and a tick during which the thread was switched out
//!    is set aside. The percentiles of the remaining ticks show the code's own jitter on a
//!    machine that other work shares; what they cannot see is an interrupt or a hypervisor
//!    stealing the core without a switch.
//!
//! A control then runs the same number of "ticks" of fixed work, the same forward-kinematics
//! call repeated to take about the solver's median: its own time never varies, so whatever
//! tail it shows is the machine's (interrupts, the hypervisor), the floor under any solver's
//! p99.9 here.
//!
//! The default tick counts: 10^6 for BAORNN (paper and 16 iterations), DLS and a small PSO
//! (10 particles × 5 iterations); 10^4 for PSO with MATLAB's defaults, whose ~0.3 ms a tick
//! would make 10^6 ticks take most of an hour (twice).

use std::io::Write;
use std::time::{Duration, Instant};

use baornn_benches::clock::thread_cpu_time;
use baornn_benches::setup::{paper_problem, SolverConfig, SEED};
use baornn_benches::stats::Percentiles;
use baornn_core::prelude::*;
use nalgebra::Vector3;

/// Ticks of one 20 s run at 100 Hz.
const RUN_TICKS: usize = 2000;

struct Options {
    ticks: usize,
    pso_default_ticks: usize,
    json: Option<String>,
}

fn parse_options() -> Options {
    let mut options = Options {
        ticks: 1_000_000,
        pso_default_ticks: 10_000,
        json: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .unwrap_or_else(|| panic!("{name} needs a value"))
        };
        match arg.as_str() {
            "--ticks" => options.ticks = value("--ticks").parse().expect("--ticks N"),
            "--pso-default-ticks" => {
                options.pso_default_ticks = value("--pso-default-ticks")
                    .parse()
                    .expect("--pso-default-ticks N")
            }
            "--json" => options.json = Some(value("--json")),
            "--help" | "-h" => {
                println!(
                    "latency [--ticks N (1000000)] [--pso-default-ticks N (10000)] [--json FILE]"
                );
                std::process::exit(0);
            }
            other => panic!("unknown argument {other} (try --help)"),
        }
    }
    options
}

/// Voluntary plus involuntary context switches of this thread so far.
fn context_switches() -> i64 {
    use nix::sys::resource::{getrusage, UsageWho};
    let usage = getrusage(UsageWho::RUSAGE_THREAD).expect("getrusage(RUSAGE_THREAD)");
    (usage.voluntary_context_switches() + usage.involuntary_context_switches()) as i64
}

/// The circle from home, again every 20 s.
struct Run {
    problem: TrackingProblem<7>,
    targets: Vec<Vector3<f64>>,
    state: RobotState<7>,
    k: usize,
}

impl Run {
    fn new() -> Self {
        let problem = paper_problem();
        let circle = Circle::paper();
        let targets = (0..RUN_TICKS)
            .map(|k| circle.position((k + 1) as f64 * problem.ts()))
            .collect();
        let state = problem.robot().home();
        Self {
            problem,
            targets,
            state,
            k: 0,
        }
    }

    /// Runs `ticks` ticks of `solver`, calling `timed` with each tick's wall time.
    fn go<S: TrackingSolver<7>>(
        &mut self,
        solver: &mut S,
        ticks: usize,
        mut timed: impl FnMut(Duration),
    ) {
        for _ in 0..ticks {
            let target = Target::from(self.targets[self.k]);
            let start = Instant::now();
            let out = solver.tick(&self.problem, &self.state, &target);
            let elapsed = start.elapsed();
            self.state = out.expect("tracking states stay valid").state;
            timed(elapsed);
            self.k += 1;
            if self.k == RUN_TICKS {
                self.k = 0;
                self.state = self.problem.robot().home();
            }
        }
    }
}

struct Measured {
    label: String,
    ticks: usize,
    all: Percentiles,
    wall_mean_ns: f64,
    on_cpu_mean_ns: f64,
    undisturbed: Percentiles,
    disturbed: usize,
    control: Percentiles,
    control_calls: usize,
}

/// `ticks` timed repetitions of `calls` identical forward-kinematics calls (see the module
/// docs).
fn control(calls: usize, ticks: usize, samples: &mut Vec<u64>) -> Percentiles {
    let robot = paper_problem().robot().clone();
    let state = robot.home();
    samples.clear();
    for _ in 0..ticks {
        let start = Instant::now();
        for _ in 0..calls {
            std::hint::black_box(robot.forward(std::hint::black_box(&state)));
        }
        samples.push(nanos(start.elapsed()));
    }
    Percentiles::of(samples)
}

/// Forward-kinematics calls that take about `ns`.
fn calls_for(ns: u64) -> usize {
    let robot = paper_problem().robot().clone();
    let state = robot.home();
    let n = 100_000;
    let start = Instant::now();
    for _ in 0..n {
        std::hint::black_box(robot.forward(std::hint::black_box(&state)));
    }
    let per_call = start.elapsed().as_nanos() as f64 / n as f64;
    ((ns as f64 / per_call).round() as usize).max(1)
}

fn nanos(d: Duration) -> u64 {
    d.as_nanos() as u64
}

fn measure(config: SolverConfig, ticks: usize) -> Measured {
    let label = format!("{}/{}", config.family(), config.budget());
    let mut samples = Vec::with_capacity(ticks);

    // Warm-up: one 20 s run, so that code and data are in cache before the first timed tick.
    let mut solver = config.build(SEED);
    Run::new().go(&mut solver, RUN_TICKS, |_| {});

    // Pass 1: plain.
    let mut solver = config.build(SEED);
    let mut run = Run::new();
    let (wall0, cpu0) = (Instant::now(), thread_cpu_time());
    run.go(&mut solver, ticks, |d| samples.push(nanos(d)));
    let (wall, cpu) = (wall0.elapsed(), thread_cpu_time() - cpu0);
    // The pass's own bookkeeping is in both totals alike, so their ratio is the share of
    // the pass the thread was on a CPU; scaling the tick mean by it gives on-CPU per tick.
    let wall_mean_ns = samples.iter().sum::<u64>() as f64 / ticks as f64;
    let on_cpu_mean_ns = wall_mean_ns * cpu.as_secs_f64() / wall.as_secs_f64();
    let all = Percentiles::of(&mut samples);

    // Pass 2: the same ticks, flagging those the thread was switched out during.
    samples.clear();
    let mut solver = config.build(SEED);
    let mut run = Run::new();
    let mut disturbed = 0;
    let mut switches = context_switches();
    run.go(&mut solver, ticks, |d| {
        let now = context_switches();
        if now == switches {
            samples.push(nanos(d));
        } else {
            disturbed += 1;
        }
        switches = now;
    });
    let undisturbed = Percentiles::of(&mut samples);

    let control_calls = calls_for(all.p50);
    let control = control(control_calls, ticks, &mut samples);

    Measured {
        label,
        ticks,
        all,
        wall_mean_ns,
        on_cpu_mean_ns,
        undisturbed,
        disturbed,
        control,
        control_calls,
    }
}

/// Median cost of the two clock reads that bracket every tick.
fn timer_overhead_ns() -> u64 {
    let mut v: Vec<u64> = (0..100_000)
        .map(|_| {
            let t = Instant::now();
            nanos(t.elapsed())
        })
        .collect();
    Percentiles::of(&mut v).p50
}

fn json_percentiles(p: &Percentiles) -> String {
    format!(
        "{{\"count\": {}, \"mean_ns\": {:.1}, \"p50_ns\": {}, \"p99_ns\": {}, \"p999_ns\": {}, \
         \"max_ns\": {}, \"p999_over_p50\": {:.3}}}",
        p.count,
        p.mean,
        p.p50,
        p.p99,
        p.p999,
        p.max,
        p.tail_ratio()
    )
}

fn main() {
    let options = parse_options();
    let loadavg = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let loadavg = loadavg
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ");
    let overhead = timer_overhead_ns();
    let configs = [
        (SolverConfig::BAORNN_PAPER, options.ticks),
        (SolverConfig::Baornn { iterations: 16 }, options.ticks),
        (SolverConfig::DLS_1, options.ticks),
        (
            SolverConfig::Pso {
                swarm: Some(10),
                iterations: Some(5),
            },
            options.ticks,
        ),
        (SolverConfig::PSO_DEFAULT, options.pso_default_ticks),
    ];
    println!(
        "Per-tick latency on the circle (restarted from home every 20 s), ns; load average at \
         start {loadavg}; one clock-read pair costs {overhead} ns (included)."
    );
    if options.pso_default_ticks < options.ticks {
        println!(
            "pso/default runs {} ticks, not {}: at ~0.3 ms a tick the full count would take \
             most of an hour per pass.",
            options.pso_default_ticks, options.ticks
        );
    }
    println!();
    println!(
        "| solver | ticks | mean (wall) | mean (on-CPU) | p50 | p99 | p99.9 | max | p99.9/p50 \
         | undisturbed ticks | p50 | p99 | p99.9 | max | p99.9/p50 |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut results = Vec::new();
    for (config, ticks) in configs {
        let m = measure(config, ticks);
        let (a, u) = (&m.all, &m.undisturbed);
        println!(
            "| {} | {} | {:.0} | {:.0} | {} | {} | {} | {} | {:.2} | {} ({} set aside) | {} | {} \
             | {} | {} | {:.2} |",
            m.label,
            m.ticks,
            m.wall_mean_ns,
            m.on_cpu_mean_ns,
            a.p50,
            a.p99,
            a.p999,
            a.max,
            a.tail_ratio(),
            u.count,
            m.disturbed,
            u.p50,
            u.p99,
            u.p999,
            u.max,
            u.tail_ratio()
        );
        std::io::stdout().flush().ok();
        results.push(m);
    }

    println!(
        "\nControl: the same number of ticks of fixed work (identical forward-kinematics calls \
         adding up to about the solver's p50), ns:\n"
    );
    println!("| beside | FK calls a tick | p50 | p99 | p99.9 | max | p99.9/p50 |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for m in &results {
        let c = &m.control;
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.2} |",
            m.label,
            m.control_calls,
            c.p50,
            c.p99,
            c.p999,
            c.max,
            c.tail_ratio()
        );
    }

    if let Some(path) = options.json {
        let entries: Vec<String> = results
            .iter()
            .map(|m| {
                format!(
                    "    {{\"solver\": \"{}\", \"ticks\": {}, \"wall_mean_ns\": {:.1}, \
                     \"on_cpu_mean_ns\": {:.1}, \"all\": {}, \"undisturbed\": {}, \
                     \"disturbed_ticks\": {}, \"control_fk_calls\": {}, \"control\": {}}}",
                    m.label,
                    m.ticks,
                    m.wall_mean_ns,
                    m.on_cpu_mean_ns,
                    json_percentiles(&m.all),
                    json_percentiles(&m.undisturbed),
                    m.disturbed,
                    m.control_calls,
                    json_percentiles(&m.control)
                )
            })
            .collect();
        let json = format!(
            "{{\n  \"trajectory\": \"circle, from home every 20 s\",\n  \"loadavg\": \"{loadavg}\",\n  \
             \"timer_overhead_ns\": {overhead},\n  \"results\": [\n{}\n  ]\n}}\n",
            entries.join(",\n")
        );
        std::fs::write(&path, json).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        println!("\nwrote {path}");
    }
}
