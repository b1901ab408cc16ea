//! Small dense networks for PPO (SPEC 9): multilayer perceptrons with ReLU hidden layers
//! ([`mlp`]), a diagonal Gaussian policy with a state-independent log-std ([`gaussian`]), a
//! categorical policy ([`categorical`]), either one as a [`policy::Policy`], and Adam with
//! global gradient-norm clipping ([`adam`]).
//!
//! Matrices are `nalgebra` column-major [`DMatrix`]es with **one sample per column**: a
//! minibatch of B observations of dimension n is an n × B matrix, so each sample is contiguous.
//! Products go straight to `matrixmultiply`'s `sgemm`/`dgemm` (transposes are free there, they
//! are strides), into matrices that are reused from call to call.
//!
//! Everything is generic over a [`Scalar`] (`f32` and `f64`): the gradient checks of
//! `tests/nn.rs` run in `f64` against central finite differences, training runs in `f32`.

pub mod adam;
pub mod categorical;
pub mod gaussian;
pub mod mlp;
pub mod policy;

use nalgebra::DMatrix;
use rand::rngs::StdRng;
use rand::Rng;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// The floating-point types the networks compute in.
pub trait Scalar:
    nalgebra::RealField + Copy + Send + Sync + Serialize + DeserializeOwned + 'static
{
    /// The value of an `f64` in this type (rounded).
    fn of(x: f64) -> Self;

    /// This value as an `f64` (exact).
    fn to_f64(self) -> f64;

    /// One sample through a dense layer: y = b + W·x (W column-major, `y.len()` rows), then
    /// max(·, 0) when `relu`. Inputs that are 0 are skipped (after a ReLU, about half).
    fn dense_one(w: &[Self], x: &[Self], b: &[Self], y: &mut [Self], relu: bool) {
        dense_one_kernel(w, x, b, y, relu)
    }

    /// `c ← α·a·b + β·c` on raw strided storage (`matrixmultiply`'s convention).
    ///
    /// # Safety
    /// The pointers and strides must describe valid m × k, k × n and m × n matrices, and `c`
    /// must not alias `a` or `b`.
    #[allow(clippy::too_many_arguments)]
    unsafe fn gemm_raw(
        m: usize,
        k: usize,
        n: usize,
        alpha: Self,
        a: *const Self,
        rsa: isize,
        csa: isize,
        b: *const Self,
        rsb: isize,
        csb: isize,
        beta: Self,
        c: *mut Self,
        rsc: isize,
        csc: isize,
    );
}

#[inline(always)]
fn dense_one_kernel<T: Scalar>(w: &[T], x: &[T], b: &[T], y: &mut [T], relu: bool) {
    y.copy_from_slice(b);
    for (col, &xk) in w.chunks_exact(y.len()).zip(x) {
        if xk != T::zero() {
            for (o, &w) in y.iter_mut().zip(col) {
                *o += w * xk;
            }
        }
    }
    if relu {
        for o in y.iter_mut() {
            *o = if *o > T::zero() { *o } else { T::zero() };
        }
    }
}

/// [`Scalar::dense_one`] compiled for AVX2 (no FMA contraction: the same bits as the
/// portable loop).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn dense_one_avx2(w: &[f32], x: &[f32], b: &[f32], y: &mut [f32], relu: bool) {
    dense_one_kernel(w, x, b, y, relu)
}

impl Scalar for f32 {
    fn of(x: f64) -> f32 {
        x as f32
    }
    fn dense_one(w: &[f32], x: &[f32], b: &[f32], y: &mut [f32], relu: bool) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2.
            return unsafe { dense_one_avx2(w, x, b, y, relu) };
        }
        dense_one_kernel(w, x, b, y, relu)
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    unsafe fn gemm_raw(
        m: usize,
        k: usize,
        n: usize,
        alpha: f32,
        a: *const f32,
        rsa: isize,
        csa: isize,
        b: *const f32,
        rsb: isize,
        csb: isize,
        beta: f32,
        c: *mut f32,
        rsc: isize,
        csc: isize,
    ) {
        // SAFETY: forwarded from the caller's contract.
        unsafe {
            matrixmultiply::sgemm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc)
        }
    }
}

impl Scalar for f64 {
    fn of(x: f64) -> f64 {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    unsafe fn gemm_raw(
        m: usize,
        k: usize,
        n: usize,
        alpha: f64,
        a: *const f64,
        rsa: isize,
        csa: isize,
        b: *const f64,
        rsb: isize,
        csb: isize,
        beta: f64,
        c: *mut f64,
        rsc: isize,
        csc: isize,
    ) {
        // SAFETY: forwarded from the caller's contract.
        unsafe {
            matrixmultiply::dgemm(m, k, n, alpha, a, rsa, csa, b, rsb, csb, beta, c, rsc, csc)
        }
    }
}

/// Whether an operand of [`gemm`] is used as is or transposed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// As stored.
    N,
    /// Transposed.
    T,
}

/// `c ← α·op(a)·op(b) + β·c`. `c` must already have the product's shape (checked).
///
/// # Panics
/// On mismatched shapes: a bug of the caller, never a consequence of user input.
pub fn gemm<T: Scalar>(
    alpha: T,
    a: &DMatrix<T>,
    ta: Op,
    b: &DMatrix<T>,
    tb: Op,
    beta: T,
    c: &mut DMatrix<T>,
) {
    // column-major: element (i, j) at i + j·nrows, so the row stride is 1 and the column
    // stride nrows; a transpose swaps them.
    let view = |m: &DMatrix<T>, t: Op| {
        let (r, c, rs, cs) = (m.nrows(), m.ncols(), 1isize, m.nrows() as isize);
        match t {
            Op::N => (r, c, rs, cs),
            Op::T => (c, r, cs, rs),
        }
    };
    let (m, k, rsa, csa) = view(a, ta);
    let (k2, n, rsb, csb) = view(b, tb);
    assert!(k == k2 && c.nrows() == m && c.ncols() == n, "gemm: shapes do not match");
    let (rsc, csc) = (1isize, c.nrows() as isize);
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: the shapes and strides describe the three matrices' own storage, and `c` is
    // borrowed mutably, so it cannot alias `a` or `b`.
    unsafe {
        T::gemm_raw(
            m,
            k,
            n,
            alpha,
            a.as_ptr(),
            rsa,
            csa,
            b.as_ptr(),
            rsb,
            csb,
            beta,
            c.as_mut_ptr(),
            rsc,
            csc,
        )
    }
}

/// Gives `m` the shape rows × cols, reallocating only when the shape changes.
pub fn fit<T: Scalar>(m: &mut DMatrix<T>, rows: usize, cols: usize) {
    if m.nrows() != rows || m.ncols() != cols {
        *m = DMatrix::zeros(rows, cols);
    }
}

/// A standard normal draw (Box–Muller, one of the pair), from `rng` alone.
pub fn standard_normal(rng: &mut StdRng) -> f64 {
    // u1 in (0, 1]: ln never sees 0
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The parameters (or gradients) of a model, as a fixed list of flat tensors.
pub trait Params<T: Scalar> {
    /// The tensors, in a fixed order.
    fn tensors(&self) -> Vec<&[T]>;

    /// The same tensors, to change.
    fn tensors_mut(&mut self) -> Vec<&mut [T]>;

    /// The number of scalars.
    fn len(&self) -> usize {
        self.tensors().iter().map(|t| t.len()).sum()
    }

    /// Whether there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether every scalar is finite.
    fn all_finite(&self) -> bool {
        self.tensors().iter().all(|t| t.iter().all(|x| x.is_finite()))
    }

    /// The sum of the squares (in f64).
    fn square_norm(&self) -> f64 {
        // eight independent partial sums: the loop vectorises and does not wait on one add
        let mut acc = [0f64; 8];
        for t in self.tensors() {
            let chunks = t.chunks_exact(8);
            let rest = chunks.remainder();
            for c in chunks {
                for (a, &x) in acc.iter_mut().zip(c) {
                    let x = x.to_f64();
                    *a += x * x;
                }
            }
            for (a, &x) in acc.iter_mut().zip(rest) {
                let x = x.to_f64();
                *a += x * x;
            }
        }
        acc.iter().sum()
    }

    /// Multiplies every scalar by `k`.
    fn scale(&mut self, k: T) {
        for t in self.tensors_mut() {
            t.iter_mut().for_each(|x| *x *= k);
        }
    }

    /// Every scalar as f64, flattened in tensor order.
    fn to_vec_f64(&self) -> Vec<f64> {
        self.tensors().iter().flat_map(|t| t.iter()).map(|x| x.to_f64()).collect()
    }
}

/// Scales gradients so that their joint Euclidean norm is at most `max_norm` (as PyTorch's
/// `clip_grad_norm_`: factor max_norm / (norm + 1e-6) when below 1); returns the norm before.
pub fn clip_grad_norm<T: Scalar>(grads: &mut [&mut dyn Params<T>], max_norm: f64) -> f64 {
    let norm = grads.iter().map(|g| g.square_norm()).sum::<f64>().sqrt();
    let k = max_norm / (norm + 1e-6);
    if k < 1.0 {
        for g in grads.iter_mut() {
            g.scale(T::of(k));
        }
    }
    norm
}
