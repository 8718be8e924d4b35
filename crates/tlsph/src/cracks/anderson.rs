//! Anderson acceleration of the faces' Newton iteration within a step.
//!
//! The Newton correction of the openings (`Cracks::newton_target`) models each particle's
//! stiffness by its elastic modulus (at least), so where the particles flow plastically, or the
//! bulk viscosity stiffens them, the model is stiffer than the response and the plain iteration
//! `x_{k+1} = g(x_k)` converges linearly, by a few per cent per iteration in a fragmented plate
//! (docs/cracks.md, the free-edge plate). Anderson mixing of depth `m` (Anderson 1965; the form of
//! Walker & Ni 2011, SIAM J. Numer. Anal. 49, 1715, eq. 2.1 with mixing 1) takes instead
//! ```text
//! x_{k+1} = g_k - dG_k gamma_k,   gamma_k = argmin | f_k - dF_k gamma |_2,   f_k = g_k - x_k
//! ```
//! with `dF_k`, `dG_k` the differences of the last `m` residuals and targets. On a linear
//! fixed-point problem it is GMRES, so it removes the slow modes of the model's over-stiffness
//! together; on the piecewise-linear step of the faces it is restarted (plain step) whenever the
//! residual grows beyond twice the smallest since the last restart. The fixed point is the same
//! as the plain iteration's: only the path to it changes.

use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;

/// The history of an Anderson iteration over vectors of one length.
pub(super) struct Anderson {
    depth: usize,
    previous: Option<(Vec<f64>, Vec<f64>)>,
    residuals: VecDeque<Vec<f64>>,
    targets: VecDeque<Vec<f64>>,
    smallest: f64,
}

impl Anderson {
    /// An empty history of depth `depth` (0: the plain iteration).
    pub(super) fn new(depth: usize) -> Self {
        Self {
            depth,
            previous: None,
            residuals: VecDeque::new(),
            targets: VecDeque::new(),
            smallest: f64::INFINITY,
        }
    }

    /// The next iterate from the current one `x` and its target `g = g(x)`.
    pub(super) fn next(&mut self, x: &[f64], g: &[f64]) -> Vec<f64> {
        let f: Vec<f64> = g.iter().zip(x).map(|(g, x)| g - x).collect();
        let norm = f.iter().map(|v| v * v).sum::<f64>().sqrt();
        if let Some((f0, g0)) = self.previous.take() {
            if norm > 2.0 * self.smallest {
                self.residuals.clear();
                self.targets.clear();
                self.smallest = norm;
            } else {
                self.residuals
                    .push_back(f.iter().zip(&f0).map(|(a, b)| a - b).collect());
                self.targets
                    .push_back(g.iter().zip(&g0).map(|(a, b)| a - b).collect());
                if self.residuals.len() > self.depth {
                    self.residuals.pop_front();
                    self.targets.pop_front();
                }
            }
        }
        self.smallest = self.smallest.min(norm);
        let mut next = g.to_vec();
        let m = self.residuals.len();
        if m > 0 {
            let n = f.len();
            let df = DMatrix::from_fn(n, m, |r, c| self.residuals[c][r]);
            let rhs = DVector::from_column_slice(&f);
            let scale = df.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if scale > 0.0 {
                if let Ok(gamma) = df.svd(true, true).solve(&rhs, 1e-12 * scale) {
                    for (c, dg) in self.targets.iter().enumerate() {
                        for (v, d) in next.iter_mut().zip(dg) {
                            *v -= gamma[c] * d;
                        }
                    }
                }
            }
        }
        self.previous = Some((f, g.to_vec()));
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear contraction `g(x) = x + 0.04 (b - A x)`, the plain iteration's rate on the
    /// slow mode being 0.96 per step: Anderson reaches the fixed point in a few iterations.
    #[test]
    fn anderson_solves_a_slow_linear_contraction() {
        let a = [[1.0, 0.3, 0.0], [0.3, 0.5, 0.1], [0.0, 0.1, 0.2]];
        let b = [1.0, 2.0, 3.0];
        let g = |x: &[f64]| -> Vec<f64> {
            (0..3)
                .map(|i| x[i] + 0.04 * (b[i] - (0..3).map(|j| a[i][j] * x[j]).sum::<f64>()))
                .collect()
        };
        let exact = DMatrix::from_fn(3, 3, |r, c| a[r][c])
            .lu()
            .solve(&DVector::from_column_slice(&b))
            .unwrap();
        let mut plain = vec![0.0; 3];
        for _ in 0..10 {
            plain = g(&plain);
        }
        let mut mixing = Anderson::new(5);
        let mut x = vec![0.0; 3];
        for _ in 0..10 {
            let target = g(&x);
            x = mixing.next(&x, &target);
        }
        let error = |v: &[f64]| (0..3).map(|i| (v[i] - exact[i]).abs()).fold(0.0, f64::max);
        assert!(
            error(&x) < 1e-8 * error(&plain),
            "{} vs {}",
            error(&x),
            error(&plain)
        );
    }
}
