//! The obstacle scene of the clearance benchmarks: eight mixed obstacles around a robot
//! standing near the origin, and states of the robot among them.

use mm_kinematics::collision::{Capsule, HalfSpace, Obstacle, OrientedBox, Sphere};
use mm_kinematics::{MobileManipulator, RobotState};
use nalgebra::{Rotation3, Vector3};

/// A floor and a wall (half-spaces), a table top and a tilted shelf (boxes), a pillar and a
/// pipe (capsules) and two balls, all within reach of an iiwa14 on a cart near the origin.
pub fn eight_obstacles() -> [Obstacle; 8] {
    let v = Vector3::new;
    let shelf = Rotation3::from_euler_angles(0.0, 0.1, 0.3).into_inner();
    [
        HalfSpace::new(v(0.0, 0.0, 1.0), 0.0).map(Obstacle::from),
        HalfSpace::new(v(-1.0, 0.0, 0.0), -1.5).map(Obstacle::from),
        OrientedBox::axis_aligned(v(0.9, 0.0, 0.35), v(0.3, 0.5, 0.35)).map(Obstacle::from),
        OrientedBox::new(v(0.0, 0.9, 1.0), v(0.4, 0.15, 0.02), shelf).map(Obstacle::from),
        Capsule::new(v(-0.6, 0.6, 0.0), v(-0.6, 0.6, 2.0), 0.1).map(Obstacle::from),
        Capsule::new(v(-1.0, -1.0, 1.6), v(1.0, -1.0, 1.6), 0.05).map(Obstacle::from),
        Sphere::new(v(0.5, -0.5, 1.2), 0.15).map(Obstacle::from),
        Sphere::new(v(-0.4, -0.6, 0.8), 0.1).map(Obstacle::from),
    ]
    .map(|o| o.expect("the scene's obstacles are valid"))
}

/// `n` seeded random states: [`state_ring`](crate::state_ring)'s joints (uniform within
/// their limits) and headings, with the cart brought within 0.3 m of the origin.
pub fn scene_states<const N: usize>(
    robot: &MobileManipulator<N>,
    n: usize,
    seed: u64,
) -> Vec<RobotState<N>> {
    let mut states = crate::state_ring(robot, n, seed);
    for s in &mut states {
        // state_ring spreads the cart over ±5 m.
        s.cart.x *= 0.06;
        s.cart.y *= 0.06;
    }
    states
}
