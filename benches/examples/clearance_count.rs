//! Instructions per clearance call, independent of the machine's load: run a number of calls
//! of one function over the bench's ring of states under callgrind, twice, and divide the
//! difference. `scripts`-free recipe (the numbers in the collision report came from it):
//!
//! ```text
//! cargo build --release -p baornn-benches --example clearance_count
//! for n in 0 20000; do valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$n \
//!     target/release/examples/clearance_count clearance $n; done
//! ```
//!
//! and read the `summary:` lines (or `callgrind_annotate`); modes: `fk`, `poses`,
//! `clearance`, `at_least`, and `placed` / `placed_at_least`: the same two queries on link
//! poses computed before the calls (the distance phase alone).

use std::hint::black_box;

use baornn_benches::obstacles::{eight_obstacles, scene_states};
use mm_kinematics::collision::{clearance, clearance_at_least, iiwa14_collision_model};
use mm_kinematics::iiwa14;

const RING: usize = 1024;

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "clearance".into());
    let calls: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(10_000);
    let robot = iiwa14::<7>();
    let model = iiwa14_collision_model::<8>();
    let obstacles = eight_obstacles();
    let states = scene_states(&robot, RING, 7);
    let placed: Vec<_> = states.iter().map(|s| robot.link_poses(s)).collect();
    let mut acc = 0.0;
    for i in 0..calls {
        let s = black_box(&states[i & (RING - 1)]);
        acc += match mode.as_str() {
            "fk" => robot.forward(s).z,
            "poses" => black_box(robot.link_poses(s)).dof() as f64,
            "clearance" => {
                let poses = robot.link_poses(s);
                clearance(&model, &poses, black_box(&obstacles)).map_or(0.0, |c| c.distance)
            }
            "at_least" => {
                let poses = robot.link_poses(s);
                f64::from(u8::from(
                    clearance_at_least(&model, &poses, black_box(&obstacles), 0.05)
                        .unwrap_or(false),
                ))
            }
            "placed" => clearance(
                &model,
                black_box(&placed[i & (RING - 1)]),
                black_box(&obstacles),
            )
            .map_or(0.0, |c| c.distance),
            "placed_at_least" => f64::from(u8::from(
                clearance_at_least(
                    &model,
                    black_box(&placed[i & (RING - 1)]),
                    black_box(&obstacles),
                    0.05,
                )
                .unwrap_or(false),
            )),
            other => panic!("unknown mode {other}"),
        };
    }
    println!("{mode}: {calls} calls, checksum {acc}");
}
