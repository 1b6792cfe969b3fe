//! PSO's ticks are pinned bit for bit: a digest of every field of every outcome over chained
//! ticks, on every base kind, with and without joint velocity limits, swarm sizes that are
//! and are not a multiple of any vector width, the neighbourhood that spans the whole swarm,
//! a pose objective, a clearance constraint and a chain with fewer joints than its capacity,
//! against the digests the same runs printed with PSO's random stream (eight xoshiro256+
//! lanes, `pso::stream`). The stream gives the same numbers at every vector width (tested in
//! `pso`), so these digests hold on SSE2, AVX2 and AVX-512 machines alike. A change to PSO's
//! arithmetic or its random stream moves them; a change of speed must not. Two runs end
//! every tick at the warm start and so pin the tick's bookkeeping rather than the stream:
//! the pose objective and robot 0's swarm of 2 (its two constraint sets then give one
//! digest).

mod common;

use baornn_core::prelude::*;
use baornn_core::{ClearanceConstraint, TickOutcome, CLEARANCE_SHAPES};
use common::*;
use mm_kinematics::collision::{
    default_cart_footprint, iiwa14_collision_model, Body, Capsule, ObstacleSet,
};
use mm_kinematics::Base;
use nalgebra::Vector3;

/// Folds a word into the digest (FNV-1a over the eight bytes).
fn fold(digest: &mut u64, word: u64) {
    for b in word.to_le_bytes() {
        *digest ^= u64::from(b);
        *digest = digest.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

fn fold_outcome<const N: usize>(digest: &mut u64, o: &TickOutcome<N>) {
    for v in o
        .state
        .q
        .iter()
        .chain(&[o.state.cart.x, o.state.cart.y, o.state.cart.psi])
    {
        fold(digest, v.to_bits());
    }
    fold(digest, o.objective.to_bits());
    let (c, n) = o.base_command.values();
    for v in c {
        fold(digest, v.to_bits());
    }
    fold(digest, n as u64);
    for v in o.joint_velocities {
        fold(digest, v.to_bits());
    }
    fold(
        digest,
        (u64::from(o.evaluations) << 32) | u64::from(o.iterations),
    );
    fold(digest, format!("{:?}", o.status).len() as u64);
}

/// `ticks` chained ticks along the paper's circle moved to start at the tip of `start`
/// (so every base kind, the fixed one included, has a reachable path), folded into one digest.
fn digest<const N: usize, const S: usize, O: Objective<N>>(
    problem: &TrackingProblem<N, O>,
    params: PsoParams,
    seed: u64,
    start: RobotState<N>,
    ticks: usize,
) -> u64 {
    let mut pso = Pso::<N, S>::new(params, seed).unwrap();
    let tip = problem.robot().forward(&start);
    // The start's tool orientation, for the pose objective (the others ignore it).
    let rotation = problem
        .robot()
        .forward_pose(&start)
        .rotation
        .to_rotation_matrix();
    let circle = Circle::paper();
    let offset = tip - circle.position(0.0);
    let mut state = start;
    let mut d = 0xcbf2_9ce4_8422_2325;
    for k in 1..=ticks {
        let target = Target {
            position: circle.position(k as f64 * problem.ts()) + offset,
            rotation: Some(rotation),
            velocity: nalgebra::Vector3::zeros(),
        };
        let out = pso.tick(problem, &state, &target).unwrap();
        fold_outcome(&mut d, &out);
        state = out.state;
    }
    d
}

fn small(swarm: usize, iterations: u32) -> PsoParams {
    PsoParams {
        swarm_size: Some(swarm),
        max_iterations: Some(iterations),
        ..PsoParams::default()
    }
}

/// A pillar 12 cm in front of the home tip, kept 5 cm from: many particles break it.
fn pillar(robot: &MobileManipulator<7>) -> ClearanceConstraint {
    let tip = robot.forward(&robot.home());
    let mut model = iiwa14_collision_model::<CLEARANCE_SHAPES>();
    let Base::DiffDrive(cart) = robot.base() else {
        panic!("the paper's robot is on a cart");
    };
    model
        .push(Body::Cart, default_cart_footprint(cart))
        .unwrap();
    let mut obstacles = ObstacleSet::new();
    obstacles
        .push(
            Capsule::new(
                Vector3::new(tip.x + 0.12, tip.y, 0.0),
                Vector3::new(tip.x + 0.12, tip.y, 2.5),
                0.05,
            )
            .unwrap(),
        )
        .unwrap();
    ClearanceConstraint::new(model, obstacles, 0.05).unwrap()
}

/// Every digest, in the order `RECORDED` lists them.
fn digests() -> Vec<(String, u64)> {
    let mut out = Vec::new();
    for (r, robot) in robots_of_every_base().into_iter().enumerate() {
        let start = robot.home();
        for (limits, problem) in [
            (
                "paper",
                TrackingProblem::paper(robot.clone(), 0.01).unwrap(),
            ),
            ("limits", TrackingProblem::new(robot.clone(), 0.01).unwrap()),
        ] {
            for (swarm, iterations) in [(37, 9), (8, 12), (2, 5)] {
                out.push((
                    format!("robot {r} {limits} swarm {swarm}"),
                    digest::<7, 40, _>(&problem, small(swarm, iterations), r as u64, start, 6),
                ));
            }
        }
    }
    let paper = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let home = paper.robot().home();
    out.push((
        "matlab defaults".into(),
        digest::<7, 100, _>(&paper, PsoParams::default(), 42, home, 3),
    ));
    let whole = PsoParams {
        min_neighbors_fraction: 1.0,
        initial_joint_span: Some(0.05),
        ..small(25, 10)
    };
    out.push((
        "whole-swarm neighbourhood, joint span".into(),
        digest::<7, 100, _>(&paper, whole, 7, home, 5),
    ));
    let pose = paper.clone().with_objective(TaskObjective::pose());
    out.push((
        "pose objective".into(),
        digest::<7, 100, _>(&pose, small(30, 8), 11, home, 5),
    ));
    let fenced = paper.clone().with_clearance(pillar(paper.robot())).unwrap();
    out.push((
        "clearance".into(),
        digest::<7, 100, _>(&fenced, small(30, 8), 13, home, 5),
    ));
    let wide = TrackingProblem::paper(iiwa14::<9>(), 0.01).unwrap();
    out.push((
        "capacity 9, seven joints".into(),
        digest::<9, 64, _>(&wide, small(33, 8), 17, wide.robot().home(), 5),
    ));
    out
}

/// Printed by `digests()` with the vectorised stream (`cargo test -p baornn-core --test
/// pso_recorded -- --nocapture`).
const RECORDED: &[u64] = &[
    0x3b7bb69dbfddc736, // robot 0 paper swarm 37
    0x49f0931961a056b5, // robot 0 paper swarm 8
    0x7dd955cd52d9111b, // robot 0 paper swarm 2
    0x4f3df4ec21a20a54, // robot 0 limits swarm 37
    0x69af0d02b872a38f, // robot 0 limits swarm 8
    0x7dd955cd52d9111b, // robot 0 limits swarm 2
    0xada4fc727d7c4560, // robot 1 paper swarm 37
    0x5547c42a8f4e2882, // robot 1 paper swarm 8
    0x205a8f3d1234691e, // robot 1 paper swarm 2
    0x59fc3d09ab5a1381, // robot 1 limits swarm 37
    0xcb67ff53e4ff937d, // robot 1 limits swarm 8
    0xa579470a326cde28, // robot 1 limits swarm 2
    0xab59ed4d545e8a62, // robot 2 paper swarm 37
    0xf17fcc9b7c781d29, // robot 2 paper swarm 8
    0x0dd5a5c4fa27759d, // robot 2 paper swarm 2
    0x4d8d0fb180d4bd6f, // robot 2 limits swarm 37
    0xe7017f5d2b854adf, // robot 2 limits swarm 8
    0x2bf7ab35955c7d19, // robot 2 limits swarm 2
    0xf198c03f87e30436, // robot 3 paper swarm 37
    0x64135b703eb9abf8, // robot 3 paper swarm 8
    0x6fe2a987cbb41424, // robot 3 paper swarm 2
    0x1da265a5c8f868e2, // robot 3 limits swarm 37
    0x8789f8770b96c7a7, // robot 3 limits swarm 8
    0xdb2edf05fca7caec, // robot 3 limits swarm 2
    0x82964f5a101b13eb, // robot 4 paper swarm 37
    0x3235d1a64f940ea1, // robot 4 paper swarm 8
    0x80bd9b8fd6dbfd09, // robot 4 paper swarm 2
    0x016051a3cbde54e1, // robot 4 limits swarm 37
    0x05a396299b9e062e, // robot 4 limits swarm 8
    0xe8bd722f7e5e1c27, // robot 4 limits swarm 2
    0x8260e6e57fc809ff, // robot 5 paper swarm 37
    0xdb6faca16fe291f2, // robot 5 paper swarm 8
    0x3ee47a8a03c462ed, // robot 5 paper swarm 2
    0xe2f7aed82542b793, // robot 5 limits swarm 37
    0xb0fe50f5e579fcb6, // robot 5 limits swarm 8
    0xa914d3d24cfd6a62, // robot 5 limits swarm 2
    0x3192868c5b32bbbf, // robot 6 paper swarm 37
    0xa161fd2adfafd026, // robot 6 paper swarm 8
    0x903d359c531ab33f, // robot 6 paper swarm 2
    0xb086b1b9414f96b4, // robot 6 limits swarm 37
    0x8607351f0b14679b, // robot 6 limits swarm 8
    0xbf0d825ecb2bcafc, // robot 6 limits swarm 2
    0x0223b2b9ee87c0e2, // matlab defaults
    0x1cea7903469be898, // whole-swarm neighbourhood, joint span
    0x2bac145ac692f3ba, // pose objective
    0x3fe541f67ebbaef4, // clearance
    0x6df41e5994638f49, // capacity 9, seven joints
];

#[test]
fn pso_ticks_equal_the_recorded_digests_bit_for_bit() {
    let got = digests();
    for (name, d) in &got {
        println!("{d:#018x}, // {name}");
    }
    assert_eq!(got.len(), RECORDED.len(), "one recorded digest per run");
    for ((name, d), want) in got.iter().zip(RECORDED) {
        assert_eq!(d, want, "{name}: PSO's ticks moved");
    }
}
