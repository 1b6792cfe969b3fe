//! Batched forward kinematics: many states at once, each joint's arithmetic running across
//! the lanes of the widest vector unit the processor has.
//!
//! States are taken in blocks of `L` lanes and transposed on the stack into
//! structure-of-arrays form (`q[joint][lane]`), so that a joint's sine and cosine and its
//! 3×3 product are `L` independent copies of the scalar code side by side, which the
//! compiler emits as packed instructions. `L` follows the [`Width`] picked at run time:
//! 2 lanes of SSE2 (the x86-64 baseline, and the portable fallback elsewhere), 4 lanes of
//! AVX2 or 8 lanes of AVX-512. The wider kernels are compiled with those target features
//! through `pulp`'s safe dispatch, so one binary serves every x86-64 machine. A batch whose
//! length is not a multiple of `L` ends with one padded block whose extra lanes are dropped.
//! Nothing is allocated: a block lives in a few hundred bytes of stack.
//!
//! **Equal bit for bit to the single-state path.** Every lane performs exactly the
//! operations of [`SerialChain::tip_position`] and [`MobileManipulator::forward`], in the
//! same order, as separate IEEE-754 multiplies and adds: the kernels are written with plain
//! operators and Rust never contracts `a * b + c` into a fused multiply-add, even where the
//! processor has FMA. The sines and cosines come from the same staged kernel
//! (`math::sin_cos_stages`), whose huge-or-NaN fallback is per lane. The property tests
//! check `to_bits` equality for every width the processor offers.

use nalgebra::Vector3;

use crate::chain::SerialChain;
use crate::math::sin_cos_stages;
use crate::robot::{MobileManipulator, RobotState};

/// A vector width the batched kernels can run at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Width {
    /// Two lanes: SSE2 on x86-64 (always there), 128-bit vectors or scalar code elsewhere.
    Baseline,
    /// Four lanes: AVX2 with FMA (x86-64-v3); x86-64 only.
    Avx2,
    /// Eight lanes: AVX-512 F/BW/CD/DQ/VL (x86-64-v4); x86-64 only.
    Avx512,
}

impl Width {
    /// Every width, narrowest first.
    pub const ALL: [Width; 3] = [Width::Baseline, Width::Avx2, Width::Avx512];

    /// States evaluated side by side.
    pub const fn lanes(self) -> usize {
        match self {
            Width::Baseline => 2,
            Width::Avx2 => 4,
            Width::Avx512 => 8,
        }
    }

    /// Whether this processor can run the width (checked at run time; cached after the
    /// first call).
    pub fn is_available(self) -> bool {
        match self {
            Width::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Width::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Width::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest width this processor can run.
    pub fn detect() -> Width {
        if Width::Avx512.is_available() {
            Width::Avx512
        } else if Width::Avx2.is_available() {
            Width::Avx2
        } else {
            Width::Baseline
        }
    }

    /// The width's name as it appears in reports (`"sse2"`, `"avx2"`, `"avx512"`).
    pub const fn name(self) -> &'static str {
        match self {
            Width::Baseline => "sse2",
            Width::Avx2 => "avx2",
            Width::Avx512 => "avx512",
        }
    }
}

/// What is wrong with a batch handed to the batched kinematics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchError {
    /// The batch holds no state.
    Empty,
    /// The output slice does not have one entry per state.
    LengthMismatch {
        /// States given.
        states: usize,
        /// Output entries given.
        out: usize,
    },
    /// The processor lacks the requested width (see [`Width::is_available`]).
    WidthUnavailable(Width),
}

impl core::fmt::Display for BatchError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            BatchError::Empty => write!(f, "the batch is empty"),
            BatchError::LengthMismatch { states, out } => write!(
                f,
                "the batch has {states} states but the output has room for {out}"
            ),
            BatchError::WidthUnavailable(w) => {
                write!(f, "this processor cannot run the {} kernels", w.name())
            }
        }
    }
}

impl core::error::Error for BatchError {}

impl<const N: usize> SerialChain<N> {
    /// [`tip_position`](Self::tip_position) of every joint vector in `q`, written to `out`
    /// (same length), at the widest [`Width`] available; equal to it bit for bit.
    pub fn tip_positions(&self, q: &[[f64; N]], out: &mut [Vector3<f64>]) -> Result<(), BatchError> {
        self.tip_positions_at(Width::detect(), q, out)
    }

    /// As [`tip_positions`](Self::tip_positions), at the given width.
    pub fn tip_positions_at(
        &self,
        width: Width,
        q: &[[f64; N]],
        out: &mut [Vector3<f64>],
    ) -> Result<(), BatchError> {
        check(width, q.len(), out.len())?;
        dispatch(width, self, Input::Arm(q), out);
        Ok(())
    }
}

impl<const N: usize> MobileManipulator<N> {
    /// World tip positions [`forward`](Self::forward) of every state, written to `out`
    /// (same length), at the widest [`Width`] available; equal to `forward` bit for bit.
    pub fn forward_batch(
        &self,
        states: &[RobotState<N>],
        out: &mut [Vector3<f64>],
    ) -> Result<(), BatchError> {
        self.forward_batch_at(Width::detect(), states, out)
    }

    /// As [`forward_batch`](Self::forward_batch), at the given width.
    pub fn forward_batch_at(
        &self,
        width: Width,
        states: &[RobotState<N>],
        out: &mut [Vector3<f64>],
    ) -> Result<(), BatchError> {
        check(width, states.len(), out.len())?;
        dispatch(width, self.mounted(), Input::Robot(states), out);
        Ok(())
    }
}

fn check(width: Width, states: usize, out: usize) -> Result<(), BatchError> {
    if states == 0 {
        return Err(BatchError::Empty);
    }
    if states != out {
        return Err(BatchError::LengthMismatch { states, out });
    }
    if !width.is_available() {
        return Err(BatchError::WidthUnavailable(width));
    }
    Ok(())
}

/// What a batch is made of: joint vectors of the arm alone, or whole states (the cart's
/// planar pose then maps the mounted arm's tip into the world).
#[derive(Clone, Copy)]
enum Input<'a, const N: usize> {
    Arm(&'a [[f64; N]]),
    Robot(&'a [RobotState<N>]),
}

/// One batch at `L` lanes; `with_simd` runs inside a function compiled with the chosen
/// width's target features, and everything it calls is `#[inline(always)]` so that it is
/// compiled there too.
struct Job<'a, const N: usize, const L: usize> {
    chain: &'a SerialChain<N>,
    input: Input<'a, N>,
    out: &'a mut [Vector3<f64>],
}

impl<const N: usize, const L: usize> pulp::WithSimd for Job<'_, N, L> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        run::<N, L>(self.chain, self.input, self.out);
    }
}

fn dispatch<const N: usize>(
    width: Width,
    chain: &SerialChain<N>,
    input: Input<'_, N>,
    out: &mut [Vector3<f64>],
) {
    #[cfg(target_arch = "x86_64")]
    match width {
        Width::Avx512 => {
            if let Some(simd) = pulp::x86::V4::try_new() {
                let job = Job::<N, 8> { chain, input, out };
                return pulp::Simd::vectorize(simd, job);
            }
        }
        Width::Avx2 => {
            if let Some(simd) = pulp::x86::V3::try_new() {
                let job = Job::<N, 4> { chain, input, out };
                return pulp::Simd::vectorize(simd, job);
            }
        }
        Width::Baseline => {}
    }
    // `check` has ruled out an unavailable width; the baseline needs no target features.
    let _ = width;
    run::<N, 2>(chain, input, out);
}

#[inline(always)]
fn run<const N: usize, const L: usize>(
    chain: &SerialChain<N>,
    input: Input<'_, N>,
    out: &mut [Vector3<f64>],
) {
    match input {
        Input::Arm(q) => {
            for (qs, os) in q.chunks(L).zip(out.chunks_mut(L)) {
                let mut lanes = [[0.0; L]; N];
                for (l, ql) in qs.iter().enumerate() {
                    for (lane, &v) in lanes.iter_mut().zip(ql) {
                        lane[l] = v;
                    }
                }
                let [px, py, pz] = chain_block::<N, L>(chain, &lanes);
                for (l, o) in os.iter_mut().enumerate() {
                    *o = Vector3::new(px[l], py[l], pz[l]);
                }
            }
        }
        Input::Robot(states) => {
            for (ss, os) in states.chunks(L).zip(out.chunks_mut(L)) {
                robot_block::<N, L>(chain, ss, os);
            }
        }
    }
}

/// World tips of up to `L` states: the mounted arm's tip across lanes, then the cart's
/// planar rotation and translation as [`MobileManipulator::forward`] applies them.
#[inline(always)]
fn robot_block<const N: usize, const L: usize>(
    mounted: &SerialChain<N>,
    states: &[RobotState<N>],
    out: &mut [Vector3<f64>],
) {
    // Padding lanes hold the zero state; their results are dropped.
    let mut q = [[0.0; L]; N];
    let (mut x, mut y, mut psi) = ([0.0; L], [0.0; L], [0.0; L]);
    for (l, s) in states.iter().enumerate() {
        for (lane, &v) in q.iter_mut().zip(&s.q) {
            lane[l] = v;
        }
        x[l] = s.cart.x;
        y[l] = s.cart.y;
        psi[l] = s.cart.psi;
    }
    let [px, py, pz] = chain_block::<N, L>(mounted, &q);
    let (s, c) = sin_cos_stages(&psi, L);
    let mut wx = [0.0; L];
    let mut wy = [0.0; L];
    for l in 0..L {
        wx[l] = x[l] + c[l] * px[l] - s[l] * py[l];
        wy[l] = y[l] + s[l] * px[l] + c[l] * py[l];
    }
    for (l, o) in out.iter_mut().enumerate() {
        *o = Vector3::new(wx[l], wy[l], pz[l]);
    }
}

/// [`SerialChain::tip_position`] of `L` joint vectors given joint by joint (`q[j][lane]`),
/// returned coordinate by coordinate. Mirrors `tip_position` and `joint_step` operation for
/// operation (see the module docs).
#[inline(always)]
fn chain_block<const N: usize, const L: usize>(
    chain: &SerialChain<N>,
    q: &[[f64; L]; N],
) -> [[f64; L]; 3] {
    let (links, prismatic, tip) = chain.z_form();
    let mut v = [[tip.x; L], [tip.y; L], [tip.z; L]];
    for (i, (link, &is_prismatic)) in links.iter().zip(prismatic).enumerate().rev() {
        let m = &link.rotation;
        let t = &link.translation;
        let mut next = [[0.0; L]; 3];
        if is_prismatic {
            // `link.transform_point(v + q·e_z)`: nalgebra's 3×3 product sums column by column,
            // (m0·x + m1·y) + m2·z, then adds the translation.
            for l in 0..L {
                let z = v[2][l] + q[i][l];
                for (r, row) in next.iter_mut().enumerate() {
                    row[l] = m[(r, 0)] * v[0][l] + m[(r, 1)] * v[1][l] + m[(r, 2)] * z + t[r];
                }
            }
        } else {
            // The fold M·Rz(q) of `joint_step`: a0 = m0·c + m1·s, a1 = m1·c − m0·s, then
            // a0·x + a1·y + m2·z + t.
            let (s, c) = sin_cos_stages(&q[i], L);
            for l in 0..L {
                for (r, row) in next.iter_mut().enumerate() {
                    let a0 = m[(r, 0)] * c[l] + m[(r, 1)] * s[l];
                    let a1 = m[(r, 1)] * c[l] - m[(r, 0)] * s[l];
                    row[l] = a0 * v[0][l] + a1 * v[1][l] + m[(r, 2)] * v[2][l] + t[r];
                }
            }
        }
        v = next;
    }
    v
}

#[cfg(test)]
mod tests;
