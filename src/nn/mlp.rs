//! Multilayer perceptrons: dense layers, ReLU between them, a linear output.
//!
//! Layer i computes z_i = W_i·h_{i−1} + b_i (h_0 the input, one sample per column); hidden
//! layers output h_i = max(z_i, 0), the last outputs z_L. [`Mlp::forward`] keeps every h_i in a
//! [`Workspace`], which [`Mlp::backward`] reads to turn dL/dz_L into dL/dW_i, dL/db_i and, on
//! request, dL/dh_0. ReLU's derivative at 0 is taken as 0 (as PyTorch does).

use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

use super::{fit, gemm, standard_normal, Op, Params, Scalar};
use crate::error::{Error, ErrorKind, Result};

/// One dense layer: `w` is outputs × inputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Dense<T: Scalar> {
    /// The weights, outputs × inputs.
    pub w: DMatrix<T>,
    /// The biases.
    pub b: DVector<T>,
}

/// A multilayer perceptron (also used, with the same shapes, to hold its gradients).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Mlp<T: Scalar> {
    layers: Vec<Dense<T>>,
}

/// The activations of one forward pass, reused from call to call (reallocated only when the
/// batch size changes).
#[derive(Clone, Debug, Default)]
pub struct Workspace<T: Scalar> {
    outs: Vec<DMatrix<T>>,
    deltas: Vec<DMatrix<T>>,
    input_grad: DMatrix<T>,
}

impl<T: Scalar> Workspace<T> {
    /// An empty workspace.
    pub fn new() -> Workspace<T> {
        Workspace { outs: Vec::new(), deltas: Vec::new(), input_grad: DMatrix::zeros(0, 0) }
    }

    /// The output of the last forward pass.
    pub fn output(&self) -> &DMatrix<T> {
        self.outs.last().expect("a forward pass ran")
    }

    /// dL/d(input) from the last backward pass that asked for it.
    pub fn input_grad(&self) -> &DMatrix<T> {
        &self.input_grad
    }
}

/// An orthogonal matrix rows × cols scaled by `gain`, as PyTorch's `orthogonal_` makes it: the
/// QR decomposition of a standard normal matrix (transposed when wide), with the signs of R's
/// diagonal folded into Q.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut StdRng) -> DMatrix<f64> {
    let (r, c) = if rows < cols { (cols, rows) } else { (rows, cols) };
    let a = DMatrix::<f64>::from_fn(r, c, |_, _| standard_normal(rng));
    let qr = a.qr();
    let mut q = qr.q();
    let rr = qr.r();
    for j in 0..c {
        if rr[(j, j)] < 0.0 {
            q.column_mut(j).neg_mut();
        }
    }
    let q = if rows < cols { q.transpose() } else { q };
    q * gain
}

impl<T: Scalar> Mlp<T> {
    /// A network with layer widths `sizes` (input first, output last), weights orthogonal with
    /// gain `hidden_gain` on the hidden layers and `output_gain` on the last one, biases 0
    /// (Stable-Baselines3's initialisation: gains √2 hidden, 0.01 policy output, 1 value
    /// output).
    pub fn new(
        sizes: &[usize],
        hidden_gain: f64,
        output_gain: f64,
        rng: &mut StdRng,
    ) -> Result<Mlp<T>> {
        if sizes.len() < 2 || sizes.contains(&0) {
            return Err(Error::new(
                ErrorKind::Usage,
                format!("a network needs at least two layer sizes, all positive; got {sizes:?}"),
            ));
        }
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|i| {
                let gain = if i + 1 == n { output_gain } else { hidden_gain };
                let w = orthogonal(sizes[i + 1], sizes[i], gain, rng).map(T::of);
                Dense { w, b: DVector::zeros(sizes[i + 1]) }
            })
            .collect();
        Ok(Mlp { layers })
    }

    /// A network of the same shapes, all zero (a gradient accumulator).
    pub fn zeros_like(&self) -> Mlp<T> {
        Mlp {
            layers: self
                .layers
                .iter()
                .map(|l| Dense {
                    w: DMatrix::zeros(l.w.nrows(), l.w.ncols()),
                    b: DVector::zeros(l.b.len()),
                })
                .collect(),
        }
    }

    /// The layer widths, input first.
    pub fn sizes(&self) -> Vec<usize> {
        let mut s = vec![self.layers[0].w.ncols()];
        s.extend(self.layers.iter().map(|l| l.w.nrows()));
        s
    }

    /// The input width.
    pub fn input_size(&self) -> usize {
        self.layers[0].w.ncols()
    }

    /// The output width.
    pub fn output_size(&self) -> usize {
        self.layers[self.layers.len() - 1].w.nrows()
    }

    /// The layers.
    pub fn layers(&self) -> &[Dense<T>] {
        &self.layers
    }

    /// The layers, to change.
    pub fn layers_mut(&mut self) -> &mut [Dense<T>] {
        &mut self.layers
    }

    /// Multiply-adds of one forward pass over one sample.
    pub fn macs_per_sample(&self) -> usize {
        self.layers.iter().map(|l| l.w.len()).sum()
    }

    /// The forward pass over the columns of `x` (inputs × batch); returns the output
    /// (outputs × batch), also kept in `ws` with the hidden activations for [`Mlp::backward`].
    ///
    /// # Panics
    /// If `x` does not have [`Mlp::input_size`] rows (a caller's bug).
    pub fn forward<'w>(&self, x: &DMatrix<T>, ws: &'w mut Workspace<T>) -> &'w DMatrix<T> {
        assert_eq!(x.nrows(), self.input_size(), "input width");
        let batch = x.ncols();
        let n = self.layers.len();
        ws.outs.resize_with(n, || DMatrix::zeros(0, 0));
        for i in 0..n {
            let layer = &self.layers[i];
            let (before, after) = ws.outs.split_at_mut(i);
            let input = if i == 0 { x } else { &before[i - 1] };
            let out = &mut after[0];
            fit(out, layer.w.nrows(), batch);
            let relu = i + 1 < n;
            let rows = layer.b.len();
            if batch == 1 {
                // one sample (rollouts): a matrix-vector product over the non-zero inputs
                T::dense_one(
                    layer.w.as_slice(),
                    input.as_slice(),
                    layer.b.as_slice(),
                    out.as_mut_slice(),
                    relu,
                );
                continue;
            }
            gemm(T::one(), &layer.w, Op::N, input, Op::N, T::zero(), out);
            // slices, not nalgebra's strided iterators, so that these loops vectorise
            let bias = layer.b.as_slice();
            for col in out.as_mut_slice().chunks_exact_mut(rows) {
                if relu {
                    for (o, &b) in col.iter_mut().zip(bias) {
                        let z = *o + b;
                        *o = if z > T::zero() { z } else { T::zero() };
                    }
                } else {
                    for (o, &b) in col.iter_mut().zip(bias) {
                        *o += b;
                    }
                }
            }
        }
        ws.output()
    }

    /// The backward pass of the last [`Mlp::forward`] (same `x`, same `ws`): from
    /// `dout` = dL/d(output) it writes dL/dW and dL/db into `grad` (overwriting it) and, when
    /// `want_input_grad`, dL/dx into the workspace ([`Workspace::input_grad`]).
    pub fn backward(
        &self,
        x: &DMatrix<T>,
        ws: &mut Workspace<T>,
        dout: &DMatrix<T>,
        grad: &mut Mlp<T>,
        want_input_grad: bool,
    ) {
        let n = self.layers.len();
        let batch = x.ncols();
        ws.deltas.resize_with(n, || DMatrix::zeros(0, 0));
        fit(&mut ws.deltas[n - 1], dout.nrows(), dout.ncols());
        ws.deltas[n - 1].copy_from(dout);
        for i in (0..n).rev() {
            let layer = &self.layers[i];
            let input = if i == 0 { x } else { &ws.outs[i - 1] };
            let (lower, upper) = ws.deltas.split_at_mut(i);
            let delta = &upper[0];
            let g = &mut grad.layers[i];
            gemm(T::one(), delta, Op::N, input, Op::T, T::zero(), &mut g.w);
            let gb = g.b.as_mut_slice();
            gb.fill(T::zero());
            for col in delta.as_slice().chunks_exact(delta.nrows()) {
                for (gb, &d) in gb.iter_mut().zip(col) {
                    *gb += d;
                }
            }
            if i > 0 {
                let below = &mut lower[i - 1];
                fit(below, layer.w.ncols(), batch);
                gemm(T::one(), &layer.w, Op::T, delta, Op::N, T::zero(), below);
                // an unconditional store of a select vectorises; a conditional store does not
                for (d, &h) in below.as_mut_slice().iter_mut().zip(ws.outs[i - 1].as_slice()) {
                    *d = if h > T::zero() { *d } else { T::zero() };
                }
            } else if want_input_grad {
                fit(&mut ws.input_grad, layer.w.ncols(), batch);
                gemm(T::one(), &layer.w, Op::T, delta, Op::N, T::zero(), &mut ws.input_grad);
            }
        }
    }

    /// The same network in another scalar type.
    pub fn cast<U: Scalar>(&self) -> Mlp<U> {
        Mlp {
            layers: self
                .layers
                .iter()
                .map(|l| Dense {
                    w: l.w.map(|x| U::of(x.to_f64())),
                    b: l.b.map(|x| U::of(x.to_f64())),
                })
                .collect(),
        }
    }
}

impl<T: Scalar> Params<T> for Mlp<T> {
    fn tensors(&self) -> Vec<&[T]> {
        self.layers.iter().flat_map(|l| [l.w.as_slice(), l.b.as_slice()]).collect()
    }

    fn tensors_mut(&mut self) -> Vec<&mut [T]> {
        self.layers.iter_mut().flat_map(|l| [l.w.as_mut_slice(), l.b.as_mut_slice()]).collect()
    }
}
