//! What the solver benches and tools run: the paper problem, named solver configurations,
//! a tracker that holds a solver at a realistic tracking state, and synthetic arms for the
//! scaling bench.

use baornn_core::prelude::*;
use baornn_core::{TickOutcome, TrackingSummary};
use mm_kinematics::{ChainBuilder, Joint, JointKind, RigidTransform};
use nalgebra::Vector3;

/// Seed of every solver's random stream in the benches and tools.
pub const SEED: u64 = 42;

/// The paper's tick period, seconds.
pub const TS: f64 = 0.01;

/// Particle capacity of the PSO used everywhere: MATLAB's default swarm for 10 variables.
pub const SWARM_CAPACITY: usize = 100;

/// The paper problem: built-in iiwa14 on the default cart, Ts = 10 ms, no joint velocity
/// limits.
pub fn paper_problem() -> TrackingProblem<7> {
    TrackingProblem::paper(iiwa14::<7>(), TS).expect("the paper preset is valid")
}

/// The paper's problem with a clearance constraint (`dls/tick_obstacles`,
/// `baornn/iteration_obstacles` and the `dls_profile` example): the built-in iiwa14
/// collision model, the pillar the unconstrained arm sweeps through on the circle (see
/// baornn-core's `tests/clearance.rs`) and a floor 5 cm up, margin 5 cm.
pub fn obstacle_problem() -> TrackingProblem<7> {
    use baornn_core::mm_kinematics::collision::{
        iiwa14_collision_model, Capsule, HalfSpace, ObstacleSet,
    };
    let mut obstacles = ObstacleSet::new();
    let foot = Vector3::new(1.1, 0.0, 0.0);
    obstacles
        .push(Capsule::new(foot, foot + Vector3::z() * 2.5, 0.05).unwrap())
        .unwrap();
    obstacles
        .push(HalfSpace::new(Vector3::z(), 0.05).unwrap())
        .unwrap();
    let constraint =
        baornn_core::ClearanceConstraint::new(iiwa14_collision_model(), obstacles, 0.05).unwrap();
    paper_problem().with_clearance(constraint).unwrap()
}

/// A solver and its budget, as the bench ids name them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverConfig {
    /// BAORNN with the paper's constants and `iterations` per tick.
    Baornn {
        /// Iterations per tick (1 = the paper).
        iterations: u32,
    },
    /// PSO; `None` takes MATLAB's default (swarm min(100, 10·nvars), ≤ 200·nvars
    /// iterations, stall rule of 20).
    Pso {
        /// Particles.
        swarm: Option<usize>,
        /// Iteration cap.
        iterations: Option<u32>,
    },
    /// Damped least squares with `iterations` per tick.
    Dls {
        /// Iterations per tick.
        iterations: u32,
    },
}

impl SolverConfig {
    /// BAORNN, the paper's preset (one iteration per tick).
    pub const BAORNN_PAPER: Self = SolverConfig::Baornn { iterations: 1 };
    /// PSO with MATLAB's defaults.
    pub const PSO_DEFAULT: Self = SolverConfig::Pso {
        swarm: None,
        iterations: None,
    };
    /// DLS, one iteration per tick.
    pub const DLS_1: Self = SolverConfig::Dls { iterations: 1 };

    /// A fresh solver seeded with `seed`.
    pub fn build(self, seed: u64) -> AnySolver {
        match self {
            SolverConfig::Baornn { iterations } => AnySolver::Baornn(
                Baornn::new(
                    BaornnParams {
                        iterations,
                        ..BaornnParams::paper()
                    },
                    seed,
                )
                .expect("valid BAORNN parameters"),
            ),
            SolverConfig::Pso { swarm, iterations } => AnySolver::Pso(Box::new(
                Pso::new(
                    PsoParams {
                        swarm_size: swarm,
                        max_iterations: iterations,
                        ..PsoParams::default()
                    },
                    seed,
                )
                .expect("valid PSO parameters"),
            )),
            SolverConfig::Dls { iterations } => AnySolver::Dls(
                Dls::new(DlsParams {
                    iterations,
                    ..DlsParams::default()
                })
                .expect("valid DLS parameters"),
            ),
        }
    }

    /// The solver's family: "baornn", "pso" or "dls".
    pub fn family(self) -> &'static str {
        match self {
            SolverConfig::Baornn { .. } => "baornn",
            SolverConfig::Pso { .. } => "pso",
            SolverConfig::Dls { .. } => "dls",
        }
    }

    /// The budget as the `frontier` ids write it: "16" (iterations), "10x5" (swarm ×
    /// iterations) or "default".
    pub fn budget(self) -> String {
        match self {
            SolverConfig::Baornn { iterations } | SolverConfig::Dls { iterations } => {
                iterations.to_string()
            }
            SolverConfig::Pso {
                swarm: None,
                iterations: None,
            } => "default".into(),
            SolverConfig::Pso { swarm, iterations } => format!(
                "{}x{}",
                swarm.map_or("default".into(), |s| s.to_string()),
                iterations.map_or("default".into(), |i| i.to_string())
            ),
        }
    }

    /// The solver part of a `track/<trajectory>_<solver>` id: "baornn_paper", "pso"
    /// (MATLAB defaults), "dls" (one iteration); other budgets append theirs.
    pub fn track_name(self) -> String {
        match self {
            Self::BAORNN_PAPER => "baornn_paper".into(),
            Self::PSO_DEFAULT => "pso".into(),
            Self::DLS_1 => "dls".into(),
            other => format!("{}_{}", other.family(), other.budget()),
        }
    }
}

/// The configurations of the `frontier` bench: time per tick against accuracy.
pub fn frontier_configs() -> Vec<SolverConfig> {
    let mut v: Vec<SolverConfig> = [1, 4, 16, 64]
        .map(|iterations| SolverConfig::Baornn { iterations })
        .into();
    v.extend([1, 2, 4, 8].map(|iterations| SolverConfig::Dls { iterations }));
    v.extend([
        SolverConfig::Pso {
            swarm: Some(10),
            iterations: Some(5),
        },
        SolverConfig::Pso {
            swarm: Some(20),
            iterations: Some(10),
        },
        SolverConfig::PSO_DEFAULT,
    ]);
    v
}

/// The three configurations of the `track` bench, in table order.
pub fn track_configs() -> [SolverConfig; 3] {
    [
        SolverConfig::BAORNN_PAPER,
        SolverConfig::PSO_DEFAULT,
        SolverConfig::DLS_1,
    ]
}

/// Any of the three solvers behind one static dispatch (a `match`, which the branch
/// predictor learns at once), so that tools can hold a list of configurations.
#[derive(Clone, Debug)]
pub enum AnySolver {
    /// BAORNN.
    Baornn(Baornn<7>),
    /// PSO (boxed: its swarm state is about 30 KB).
    Pso(Box<Pso<7, SWARM_CAPACITY>>),
    /// DLS.
    Dls(Dls<7>),
}

impl AnySolver {
    /// Restarts the random stream (callable without naming the objective type).
    pub fn reseed(&mut self, seed: u64) {
        match self {
            AnySolver::Baornn(s) => s.reseed(seed),
            AnySolver::Pso(s) => s.reseed(seed),
            AnySolver::Dls(s) => s.reseed(seed),
        }
    }

    /// The solver's short name.
    pub fn name(&self) -> &'static str {
        match self {
            AnySolver::Baornn(s) => s.name(),
            AnySolver::Pso(s) => s.name(),
            AnySolver::Dls(s) => s.name(),
        }
    }
}

impl<O: Residual<7>> TrackingSolver<7, O> for AnySolver {
    #[inline]
    fn tick_from(
        &mut self,
        problem: &TrackingProblem<7, O>,
        current: &RobotState<7>,
        velocity: &Motion<7>,
        target: &Target,
    ) -> Result<TickOutcome<7>, CoreError> {
        match self {
            AnySolver::Baornn(s) => s.tick_from(problem, current, velocity, target),
            AnySolver::Pso(s) => s.tick_from(problem, current, velocity, target),
            AnySolver::Dls(s) => s.tick_from(problem, current, velocity, target),
        }
    }

    fn reseed(&mut self, seed: u64) {
        AnySolver::reseed(self, seed);
    }

    fn name(&self) -> &'static str {
        AnySolver::name(self)
    }
}

/// One whole paper run (20 s, 2 s settling window) of `solver` along `trajectory` from the
/// robot's home, with no per-tick callback: what the `track` benches time.
pub fn run_track<S: TrackingSolver<7> + ?Sized>(
    problem: &TrackingProblem<7>,
    solver: &mut S,
    trajectory: &PaperTrajectory,
) -> TrackingSummary<7> {
    track(
        problem,
        solver,
        trajectory,
        &problem.robot().home(),
        &TrackingOptions::default(),
        |_| {},
    )
    .expect("the paper runs are valid")
}

/// A solver held at a realistic tracking state: it first tracks `trajectory` from home for
/// `settle` seconds, then every [`tick`](Self::tick) is the next tick of the run. At the end
/// of the paper's 20 s the run goes back to the state after `settle` (not to home), so that
/// the start-up transient is timed once, not every lap.
///
/// The targets are computed up front: timing a tick should not time the trajectory.
#[derive(Clone, Debug)]
pub struct SteadyTracker<S, O = TipPosition> {
    problem: TrackingProblem<7, O>,
    solver: S,
    targets: Vec<Target>,
    first: usize,
    start: RobotState<7>,
    state: RobotState<7>,
    k: usize,
}

impl<O: Objective<7>, S: TrackingSolver<7, O>> SteadyTracker<S, O> {
    /// Tracks `trajectory` with `solver` for `settle` seconds (at most 20).
    pub fn new<T: Trajectory>(
        problem: TrackingProblem<7, O>,
        mut solver: S,
        trajectory: &T,
        settle: f64,
    ) -> Self {
        let options = TrackingOptions::default();
        let ticks = options.ticks(problem.ts());
        let targets: Vec<_> = (0..ticks)
            .map(|k| {
                let t = (k + 1) as f64 * problem.ts();
                Target {
                    position: trajectory.position(t),
                    rotation: trajectory.rotation(t),
                    velocity: nalgebra::Vector3::zeros(),
                }
            })
            .collect();
        let settled = track(
            &problem,
            &mut solver,
            trajectory,
            &problem.robot().home(),
            &TrackingOptions {
                duration: settle.min(options.duration),
                ..options
            },
            |_| {},
        )
        .expect("the paper runs are valid");
        let first = settled.ticks.min(ticks - 1);
        Self {
            problem,
            solver,
            targets,
            first,
            start: settled.final_state,
            state: settled.final_state,
            k: first,
        }
    }

    /// The next tick of the run.
    #[inline]
    pub fn tick(&mut self) -> TickOutcome<7> {
        let out = self
            .solver
            .tick(&self.problem, &self.state, &self.targets[self.k])
            .expect("tracking states stay valid");
        self.state = out.state;
        self.k += 1;
        if self.k == self.targets.len() {
            self.k = self.first;
            self.state = self.start;
        }
        out
    }

    /// The current state and the target of the next tick.
    pub fn current(&self) -> (&RobotState<7>, &Target) {
        (&self.state, &self.targets[self.k])
    }

    /// The problem.
    pub fn problem(&self) -> &TrackingProblem<7, O> {
        &self.problem
    }

    /// The solver.
    pub fn solver_mut(&mut self) -> &mut S {
        &mut self.solver
    }
}

/// Length of every synthetic arm, metres: the same whatever m, so that the targets are alike.
const SYNTHETIC_REACH: f64 = 1.0;

/// A serial arm of `m ≤ N` revolute joints on the default cart: links of 1/m m along z,
/// joint axes alternating z and y (a y-only or z-only arm would be planar), limits ±2.9 rad,
/// 1.5 rad/s.
pub fn synthetic_robot<const N: usize>(m: usize) -> MobileManipulator<N> {
    let link = SYNTHETIC_REACH / m as f64;
    let mut builder = ChainBuilder::<N>::new();
    for i in 0..m {
        let axis = if i % 2 == 0 {
            Vector3::z()
        } else {
            Vector3::y()
        };
        let origin = RigidTransform::from_xyz_rpy([0.0, 0.0, link], [0.0; 3]);
        builder.joint(
            Joint::new(JointKind::Revolute, origin, axis, -2.9, 2.9, 1.5)
                .expect("a valid synthetic joint"),
        );
    }
    builder.fixed(RigidTransform::from_xyz_rpy([0.0, 0.0, link], [0.0; 3]));
    let chain = builder.build().expect("m ≤ N joints");
    MobileManipulator::new(DiffDriveCart::default(), chain).expect("a valid robot")
}

/// The scaling bench's tick: a synthetic robot with `m` joints bent away from its straight
/// (singular) pose, and a target 10 cm from its tip.
pub fn synthetic_tick<const N: usize>(
    m: usize,
) -> (TrackingProblem<N>, RobotState<N>, Vector3<f64>) {
    let problem = TrackingProblem::paper(synthetic_robot::<N>(m), TS).expect("a valid problem");
    let mut state = problem.robot().home();
    for (i, q) in state.q[..m].iter_mut().enumerate() {
        *q = if i % 2 == 0 { 0.3 } else { -0.2 };
    }
    let target = problem.robot().forward(&state) + Vector3::new(0.06, -0.05, 0.06);
    (problem, state, target)
}
