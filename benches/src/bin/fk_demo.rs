//! Prints the built-in iiwa14's world tip at home and the time of one forward-kinematics
//! call, then of the batched kinematics (`forward_batch`, 64 states a call) at each vector
//! width the CPU offers: `cargo run --release -p baornn-benches --bin fk_demo`.
//!
//! A quick look, not a benchmark: wall time over a ring of random states, best of five runs
//! (the least disturbed by other work on the machine), and on Linux the thread's on-CPU time
//! too, which leaves out the time other processes held the core. `cargo bench -p
//! baornn-benches --bench fk` gives the statistically careful numbers.

use std::hint::black_box;
use std::time::Instant;

use baornn_benches::state_ring;
use mm_kinematics::{iiwa14, Width};
use nalgebra::Vector3;

const RING: usize = 1024;
const CALLS: usize = 2_000_000;

/// Micrometre resolution, without the "-0.000000" that rounding noise of 1e-17 would print.
fn metres(v: f64) -> String {
    let s = format!("{v:.6}");
    if s == "-0.000000" {
        s[1..].to_string()
    } else {
        s
    }
}

/// Nanoseconds this thread has run on a CPU, from `/proc/thread-self/schedstat` (Linux), or
/// `None` elsewhere. The kernel updates it at ticks and switches, so it suits runs of many
/// milliseconds, not single calls.
fn on_cpu_ns() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    stat.split_whitespace().next()?.parse().ok()
}

fn main() {
    let robot = iiwa14::<7>();
    let home = robot.home();
    let tip = robot.forward(&home);
    println!(
        "iiwa14 on the default cart (L = {} m), all joints at 0:",
        robot.cart().map_or(0.0, |c| c.mount_height)
    );
    println!(
        "  world tip = [{}, {}, {}] m",
        metres(tip.x),
        metres(tip.y),
        metres(tip.z)
    );

    let states = state_ring(&robot, RING, 1);
    let (wall, cpu) = best_of_5(CALLS, |i| {
        robot.forward(black_box(&states[i & (RING - 1)])).z
    });
    println!("  forward kinematics (cart + 7 joints), best of 5 x {CALLS} calls:");
    report(wall, cpu, "call");

    let mut out = [Vector3::zeros(); 64];
    let widths = Width::ALL.into_iter().filter(|w| w.is_available());
    for width in widths.chain([Width::detect()]) {
        let blocks = CALLS / 64;
        let (wall, cpu) = best_of_5(blocks, |i| {
            let j = (i * 64) & (RING - 1);
            robot
                .forward_batch_at(width, black_box(&states[j..j + 64]), &mut out)
                .expect("a valid batch");
            out[63].z
        });
        println!(
            "  forward_batch at {} (64 states a call), best of 5 x {blocks} calls, per state:",
            width.name()
        );
        report(wall / 64.0, cpu / 64.0, "state");
    }
}

/// Best of five runs of `calls` calls of `f(i)`: (wall, on-CPU) nanoseconds per call.
fn best_of_5(calls: usize, mut f: impl FnMut(usize) -> f64) -> (f64, f64) {
    let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        let cpu_start = on_cpu_ns();
        let start = Instant::now();
        let mut acc = 0.0;
        for i in 0..calls {
            acc += f(i);
        }
        black_box(acc);
        wall = wall.min(start.elapsed().as_secs_f64() * 1e9 / calls as f64);
        if let (Some(a), Some(b)) = (cpu_start, on_cpu_ns()) {
            cpu = cpu.min((b - a) / calls as f64);
        }
    }
    (wall, cpu)
}

fn report(wall: f64, cpu: f64, per: &str) {
    println!("    {wall:.1} ns per {per} wall-clock");
    if cpu.is_finite() {
        println!("    {cpu:.1} ns per {per} on-CPU");
    }
}
