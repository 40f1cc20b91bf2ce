//! Block-tridiagonal linear systems and their block-Thomas solve (`00-design.md` §3): the
//! Newton matrix of a beam ordered root to tip, never formed densely.

use nalgebra::{SMatrix, SVector};

/// `lower[k]·x[k−1] + diagonal[k]·x[k] + upper[k]·x[k+1] = rhs[k]`; `lower[0]` and
/// `upper[n−1]` are ignored.
#[derive(Clone, Debug)]
pub struct BlockTridiagonal<const B: usize> {
    pub lower: Vec<SMatrix<f64, B, B>>,
    pub diagonal: Vec<SMatrix<f64, B, B>>,
    pub upper: Vec<SMatrix<f64, B, B>>,
}

impl<const B: usize> BlockTridiagonal<B> {
    pub fn zeros(blocks: usize) -> Self {
        BlockTridiagonal {
            lower: vec![SMatrix::zeros(); blocks],
            diagonal: vec![SMatrix::zeros(); blocks],
            upper: vec![SMatrix::zeros(); blocks],
        }
    }

    pub fn blocks(&self) -> usize {
        self.diagonal.len()
    }

    /// Scales row `i` of every block row by `rows[i]` and column `j` of every block column by
    /// `cols[j]` (the same scaling in each block).
    pub fn scale(&mut self, rows: &SVector<f64, B>, cols: &SVector<f64, B>) {
        let apply = |m: &mut SMatrix<f64, B, B>| {
            for j in 0..B {
                for i in 0..B {
                    m[(i, j)] *= rows[i] * cols[j];
                }
            }
        };
        self.lower.iter_mut().for_each(apply);
        self.diagonal.iter_mut().for_each(apply);
        self.upper.iter_mut().for_each(apply);
    }

    /// `y = A·x`.
    pub fn multiply(&self, x: &[SVector<f64, B>]) -> Vec<SVector<f64, B>> {
        let n = self.blocks();
        (0..n)
            .map(|k| {
                let mut y = self.diagonal[k] * x[k];
                if k > 0 {
                    y += self.lower[k] * x[k - 1];
                }
                if k + 1 < n {
                    y += self.upper[k] * x[k + 1];
                }
                y
            })
            .collect()
    }

    /// Solves in place; the blocks are overwritten by their factors. Each diagonal block is
    /// factored by LU with partial pivoting; `None` if one is singular.
    pub fn solve(&mut self, rhs: &mut [SVector<f64, B>]) -> Option<()> {
        let n = self.blocks();
        for k in 0..n {
            if k > 0 {
                // upper[k−1] already holds diagonal[k−1]⁻¹·upper[k−1].
                let l = self.lower[k];
                self.diagonal[k] -= l * self.upper[k - 1];
                let r_prev = rhs[k - 1];
                rhs[k] -= l * r_prev;
            }
            let pivots = lu_factor(&mut self.diagonal[k])?;
            if k + 1 < n {
                for j in 0..B {
                    let mut col: SVector<f64, B> = self.upper[k].column(j).into_owned();
                    lu_solve(&self.diagonal[k], &pivots, &mut col);
                    self.upper[k].set_column(j, &col);
                }
            }
            lu_solve(&self.diagonal[k], &pivots, &mut rhs[k]);
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let next = rhs[k + 1];
            rhs[k] -= self.upper[k] * next;
        }
        Some(())
    }
}

/// In-place LU factorization with partial pivoting (`P·A = L·U`, unit L below the diagonal);
/// returns the row swaps, or `None` for a singular (or non-finite) matrix.
pub fn lu_factor<const B: usize>(a: &mut SMatrix<f64, B, B>) -> Option<[usize; B]> {
    let mut pivots = [0usize; B];
    for j in 0..B {
        let mut p = j;
        let mut best = a[(j, j)].abs();
        for i in j + 1..B {
            let v = a[(i, j)].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return None;
        }
        pivots[j] = p;
        if p != j {
            a.swap_rows(p, j);
        }
        let inv = 1.0 / a[(j, j)];
        for i in j + 1..B {
            a[(i, j)] *= inv;
        }
        for c in j + 1..B {
            let u = a[(j, c)];
            if u != 0.0 {
                for i in j + 1..B {
                    a[(i, c)] -= a[(i, j)] * u;
                }
            }
        }
    }
    Some(pivots)
}

/// Solves `A·x = b` in place with the factors of [`lu_factor`].
pub fn lu_solve<const B: usize>(lu: &SMatrix<f64, B, B>, pivots: &[usize; B], b: &mut SVector<f64, B>) {
    for j in 0..B {
        b.swap_rows(j, pivots[j]);
    }
    for j in 0..B {
        let bj = b[j];
        for i in j + 1..B {
            b[i] -= lu[(i, j)] * bj;
        }
    }
    for j in (0..B).rev() {
        b[j] /= lu[(j, j)];
        let bj = b[j];
        for i in 0..j {
            b[i] -= lu[(i, j)] * bj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn block_thomas_matches_dense_solve() {
        const B: usize = 4;
        let n = 5;
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut sys = BlockTridiagonal::<B>::zeros(n);
        for k in 0..n {
            sys.lower[k] = SMatrix::from_fn(|_, _| rnd());
            sys.upper[k] = SMatrix::from_fn(|_, _| rnd());
            sys.diagonal[k] = SMatrix::from_fn(|_, _| rnd()) + SMatrix::identity() * 3.0;
        }
        let rhs: Vec<SVector<f64, B>> = (0..n).map(|_| SVector::from_fn(|_, _| rnd())).collect();
        let mut dense = DMatrix::zeros(n * B, n * B);
        for k in 0..n {
            dense.view_mut((k * B, k * B), (B, B)).copy_from(&sys.diagonal[k]);
            if k > 0 {
                dense.view_mut((k * B, (k - 1) * B), (B, B)).copy_from(&sys.lower[k]);
            }
            if k + 1 < n {
                dense.view_mut((k * B, (k + 1) * B), (B, B)).copy_from(&sys.upper[k]);
            }
        }
        let b = DVector::from_iterator(n * B, rhs.iter().flat_map(|v| v.iter().copied()));
        let expected = dense.lu().solve(&b).unwrap();
        let mut x = rhs.clone();
        sys.solve(&mut x).unwrap();
        for k in 0..n {
            for i in 0..B {
                assert!((x[k][i] - expected[k * B + i]).abs() < 1e-12);
            }
        }
    }
}
