//! The swarm in rows (structure of arrays: one entry of Θ across the particles) and an
//! iteration's moves over them, compiled for the tick's vector width.

use mm_kinematics::{RobotState, StateRows};

use super::stream::{Kernel, Stream};

/// One entry's move for every particle of the swarm (MATLAB's update, entry by entry across
/// the particles): v ← w·v + c_self·u1·(own − x) + c_social·u2·(social − x), x ← x + v,
/// and a move that leaves [lo, hi] is clamped into it with that entry's velocity zeroed.
/// The same operations in the same order as one particle at a time, branch-free, so that it
/// runs in vector registers.
#[inline(always)]
fn fly(
    x: &mut [f64],
    v: &mut [f64],
    own: &[f64],
    social: &[f64],
    (u1, u2): (&[f64], &[f64]),
    (lo, hi): (f64, f64),
    (inertia, c_self, c_social): (f64, f64, f64),
) {
    for (((x, v), (own, social)), (u1, u2)) in x
        .iter_mut()
        .zip(v.iter_mut())
        .zip(own.iter().zip(social))
        .zip(u1.iter().zip(u2))
    {
        let vel = inertia * *v + c_self * *u1 * (*own - *x) + c_social * *u2 * (*social - *x);
        let moved = *x + vel;
        // `moved.clamp(lo, hi)` (lo ≤ hi) when the move leaves the box.
        let (below, above) = (moved < lo, moved > hi);
        *x = if below {
            lo
        } else if above {
            hi
        } else {
            moved
        };
        *v = if below || above { 0.0 } else { vel };
    }
}

/// One iteration's moves, entry by entry across the swarm (see [`fly`]), drawing their
/// uniforms from the stream as they go.
pub(super) struct Moves<'a, const N: usize, const S: usize> {
    pub(super) x: &'a mut Rows<N, S>,
    pub(super) velocity: &'a mut Rows<N, S>,
    pub(super) best: &'a Rows<N, S>,
    pub(super) stream: &'a mut Stream,
    pub(super) u: (&'a mut [f64; S], &'a mut [f64; S]),
    /// The instruction set the moves and their draws run with.
    pub(super) kernel: Kernel,
    pub(super) gathered: &'a mut Rows<N, S>,
    /// The neighbourhood best of each particle (its length is the swarm's).
    pub(super) social: &'a [usize],
    pub(super) bounds: (&'a RobotState<N>, &'a RobotState<N>),
    pub(super) dim: usize,
    pub(super) weights: (f64, f64, f64),
}

impl<const N: usize, const S: usize> Moves<'_, N, S> {
    /// Runs the moves inside a function compiled for the tick's kernel (AVX-512 or AVX2
    /// through `pulp`'s safe dispatch, as the batched kinematics does; the baseline
    /// otherwise): the loops are plain code the compiler vectorises at that width, the draws
    /// the stream's vector kernel. No fused multiply-add is formed (Rust never contracts a
    /// product and a sum), so every width gives the bits of the scalar code.
    #[inline]
    pub(super) fn dispatch(self) {
        self.kernel.dispatch(self);
    }

    /// The uniforms' order: entry by entry of Θ, one fill of u1 for the swarm then one of
    /// u2 (particle p from slot p; see the `stream` module for a fill's blocks). The
    /// stream's numbers do not depend on the width, nor does this order.
    #[inline(always)]
    fn run(self) {
        let n = self.social.len();
        let (lo, hi) = self.bounds;
        let (u1, u2) = self.u;
        // Particle by particle, so that each index is loaded (and checked) once for all
        // entries.
        let dof = self.dim - 3;
        for (p, &nb) in self.social.iter().enumerate() {
            for (g, b) in self.gathered.cart.iter_mut().zip(&self.best.cart) {
                g[p] = b[nb];
            }
            for (g, b) in self.gathered.q[..dof].iter_mut().zip(&self.best.q) {
                g[p] = b[nb];
            }
        }
        for i in 0..self.dim {
            self.stream.fill_with(self.kernel, &mut u1[..n]);
            self.stream.fill_with(self.kernel, &mut u2[..n]);
            fly(
                &mut self.x.row_mut(i)[..n],
                &mut self.velocity.row_mut(i)[..n],
                &self.best.row(i)[..n],
                &self.gathered.row(i)[..n],
                (&u1[..n], &u2[..n]),
                (lo.get(i), hi.get(i)),
                self.weights,
            );
        }
    }
}

impl<const N: usize, const S: usize> pulp::WithSimd for Moves<'_, N, S> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _simd: V) {
        self.run();
    }
}

/// A swarm quantity entry by entry (structure of arrays): entry i of Θ of particle p at
/// `row(i)[p]`, the cart's x, y, ψ in `cart`, joint j in `q[j]`. One entry's arithmetic then
/// runs across the particles in vector registers.
#[derive(Clone, Debug)]
pub(super) struct Rows<const N: usize, const S: usize> {
    pub(super) cart: [[f64; S]; 3],
    pub(super) q: [[f64; S]; N],
}

impl<const N: usize, const S: usize> Rows<N, S> {
    pub(super) const ZERO: Self = Self {
        cart: [[0.0; S]; 3],
        q: [[0.0; S]; N],
    };

    #[inline(always)]
    pub(super) fn row(&self, i: usize) -> &[f64; S] {
        if i < 3 {
            &self.cart[i]
        } else {
            &self.q[i - 3]
        }
    }

    #[inline(always)]
    pub(super) fn row_mut(&mut self, i: usize) -> &mut [f64; S] {
        if i < 3 {
            &mut self.cart[i]
        } else {
            &mut self.q[i - 3]
        }
    }

    /// Particle `p` set to `state`.
    #[inline(always)]
    pub(super) fn put(&mut self, p: usize, state: &RobotState<N>) {
        self.cart[0][p] = state.cart.x;
        self.cart[1][p] = state.cart.y;
        self.cart[2][p] = state.cart.psi;
        for (row, &q) in self.q.iter_mut().zip(&state.q) {
            row[p] = q;
        }
    }

    /// Particle `p` set to particle `p` of `other`.
    #[inline(always)]
    pub(super) fn copy_particle(&mut self, other: &Self, p: usize) {
        for (row, from) in self.cart.iter_mut().zip(&other.cart) {
            row[p] = from[p];
        }
        for (row, from) in self.q.iter_mut().zip(&other.q) {
            row[p] = from[p];
        }
    }

    /// Particles `..n` as rows, as the objective takes them.
    #[inline(always)]
    pub(super) fn rows(&self, n: usize) -> StateRows<'_, N> {
        StateRows {
            x: &self.cart[0][..n],
            y: &self.cart[1][..n],
            psi: &self.cart[2][..n],
            q: self.q.each_ref().map(|r| &r[..n]),
        }
    }

    /// Particle `p` as a state.
    #[inline(always)]
    pub(super) fn state(&self, p: usize) -> RobotState<N> {
        RobotState {
            cart: mm_kinematics::CartPose {
                x: self.cart[0][p],
                y: self.cart[1][p],
                psi: self.cart[2][p],
            },
            q: core::array::from_fn(|j| self.q[j][p]),
        }
    }
}
