//! Block-tridiagonal linear systems and their block-Thomas solve: the
//! Newton matrix of a beam ordered root to tip, never formed densely.

use nalgebra::{SMatrix, SVector};
use std::ops::Range;

/// `lower[k]·x[k−1] + diagonal[k]·x[k] + upper[k]·x[k+1] = rhs[k]`; `lower[0]` and
/// `upper[n−1]` are ignored. The off-diagonal blocks may be zero outside a range of columns
/// (the same for all blocks), which the solve exploits.
#[derive(Clone, Debug)]
pub struct BlockTridiagonal<const B: usize> {
    pub lower: Vec<SMatrix<f64, B, B>>,
    pub diagonal: Vec<SMatrix<f64, B, B>>,
    pub upper: Vec<SMatrix<f64, B, B>>,
    lower_columns: Range<usize>,
    upper_columns: Range<usize>,
    pivots: Vec<[usize; B]>,
}

impl<const B: usize> BlockTridiagonal<B> {
    pub fn zeros(blocks: usize) -> Self {
        Self::with_sparsity(blocks, 0..B, 0..B)
    }

    /// Off-diagonal blocks whose only nonzero columns are `lower_columns` and `upper_columns`;
    /// entries outside them must stay zero.
    pub fn with_sparsity(
        blocks: usize,
        lower_columns: Range<usize>,
        upper_columns: Range<usize>,
    ) -> Self {
        BlockTridiagonal {
            lower: vec![SMatrix::zeros(); blocks],
            diagonal: vec![SMatrix::zeros(); blocks],
            upper: vec![SMatrix::zeros(); blocks],
            lower_columns,
            upper_columns,
            pivots: Vec::new(),
        }
    }

    pub fn blocks(&self) -> usize {
        self.diagonal.len()
    }

    /// Scales row `i` of block row k by `rows[k][i]` and column `j` of block column k by
    /// `cols[k][j]`; a slice shorter than the system repeats its last entry for the remaining
    /// blocks.
    pub fn scale(&mut self, rows: &[SVector<f64, B>], cols: &[SVector<f64, B>]) {
        let at = |v: &[SVector<f64, B>], k: usize| v[k.min(v.len() - 1)];
        let n = self.blocks();
        for k in 0..n {
            let r = at(rows, k);
            self.diagonal[k].component_mul_assign(&(r * at(cols, k).transpose()));
            if k > 0 {
                self.lower[k].component_mul_assign(&(r * at(cols, k - 1).transpose()));
            }
            if k + 1 < n {
                self.upper[k].component_mul_assign(&(r * at(cols, k + 1).transpose()));
            }
        }
    }


    /// Factors in place (block LU: the blocks are overwritten by their factors); `None` if a
    /// diagonal block is singular. [`BlockTridiagonal::solve_factored`] then solves for any
    /// right-hand side.
    pub fn factor(&mut self) -> Option<()> {
        let n = self.blocks();
        self.pivots.resize(n, [0; B]);
        for k in 0..n {
            if k > 0 {
                // upper[k−1] already holds diagonal[k−1]⁻¹·upper[k−1]; only its upper columns
                // and the lower block's own columns can be nonzero.
                let l = &self.lower[k];
                let x = &self.upper[k - 1];
                for j in self.upper_columns.clone() {
                    let mut column = self.diagonal[k].column_mut(j);
                    for m in self.lower_columns.clone() {
                        column.axpy(-x[(m, j)], &l.column(m), 1.0);
                    }
                }
            }
            self.pivots[k] = lu_factor(&mut self.diagonal[k])?;
            if k + 1 < n {
                let columns = self.upper_columns.clone();
                let block = &mut self.upper[k].as_mut_slice()[columns.start * B..columns.end * B];
                let mut groups = block.chunks_exact_mut(SOLVED_TOGETHER * B);
                for group in &mut groups {
                    lu_solve_columns::<B, SOLVED_TOGETHER>(
                        self.diagonal[k].as_slice(),
                        &self.pivots[k],
                        group,
                    );
                }
                for col in groups.into_remainder().chunks_exact_mut(B) {
                    lu_solve_columns::<B, 1>(self.diagonal[k].as_slice(), &self.pivots[k], col);
                }
            }
        }
        Some(())
    }

    /// Solves with the factors of [`BlockTridiagonal::factor`], in place.
    pub fn solve_factored(&self, rhs: &mut [SVector<f64, B>]) {
        let n = self.blocks();
        for k in 0..n {
            if k > 0 {
                let r_prev = rhs[k - 1];
                for m in self.lower_columns.clone() {
                    rhs[k].axpy(-r_prev[m], &self.lower[k].column(m), 1.0);
                }
            }
            lu_solve(&self.diagonal[k], &self.pivots[k], &mut rhs[k]);
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let next = rhs[k + 1];
            for j in self.upper_columns.clone() {
                rhs[k].axpy(-next[j], &self.upper[k].column(j), 1.0);
            }
        }
    }

    /// Factors and solves in place.
    pub fn solve(&mut self, rhs: &mut [SVector<f64, B>]) -> Option<()> {
        self.factor()?;
        self.solve_factored(rhs);
        Some(())
    }
}

/// In-place LU factorization with partial pivoting (`P·A = L·U`, unit L below the diagonal,
/// U above it, and on it the reciprocals `1/U_jj`: the solves multiply by them, so that no
/// division sits on their dependency chain); returns the row swaps, or `None` for a singular
/// (or non-finite) matrix.
pub fn lu_factor<const B: usize>(a: &mut SMatrix<f64, B, B>) -> Option<[usize; B]> {
    let mut pivots = [0usize; B];
    let m = a.as_mut_slice(); // column-major: entry (i, j) at j·B + i
    for j in 0..B {
        let column = &m[j * B..(j + 1) * B];
        let (p, best) = column[j..]
            .iter()
            .enumerate()
            .fold((j, 0.0f64), |(bp, bv), (i, v)| {
                if v.abs() > bv {
                    (j + i, v.abs())
                } else {
                    (bp, bv)
                }
            });
        if !(best > 0.0 && best.is_finite()) {
            return None;
        }
        pivots[j] = p;
        if p != j {
            for c in 0..B {
                m.swap(c * B + p, c * B + j);
            }
        }
        let inv = 1.0 / m[j * B + j];
        m[j * B + j] = inv;
        for v in &mut m[j * B + j + 1..(j + 1) * B] {
            *v *= inv;
        }
        let (head, tail) = m.split_at_mut((j + 1) * B);
        let multipliers = &head[j * B + j + 1..(j + 1) * B];
        for c in tail.chunks_exact_mut(B) {
            let u = c[j];
            if u != 0.0 {
                for (x, l) in c[j + 1..].iter_mut().zip(multipliers) {
                    *x -= l * u;
                }
            }
        }
    }
    Some(pivots)
}

/// Solves `A·x = b` in place with the factors of [`lu_factor`].
pub fn lu_solve<const B: usize>(
    lu: &SMatrix<f64, B, B>,
    pivots: &[usize; B],
    b: &mut SVector<f64, B>,
) {
    lu_solve_columns::<B, 1>(lu.as_slice(), pivots, b.as_mut_slice());
}

/// Upper-block columns the factorization solves in one pass of [`lu_solve_columns`].
const SOLVED_TOGETHER: usize = 3;

/// [`lu_solve`] on a column-major factor `m` for the K columns of `x` (B entries each), in
/// place. Each substitution step is taken for every column before the next, so that the
/// columns' independent dependency chains overlap; each column sees the operations of a
/// one-column solve in the same order. K is a constant so that the loops over the columns
/// unroll.
fn lu_solve_columns<const B: usize, const K: usize>(m: &[f64], pivots: &[usize; B], x: &mut [f64]) {
    let (m, x) = (&m[..B * B], &mut x[..K * B]);
    for col in x.chunks_exact_mut(B) {
        for (j, &p) in pivots.iter().enumerate() {
            col.swap(j, p);
        }
    }
    for j in 0..B {
        let multipliers = &m[j * B + j + 1..(j + 1) * B];
        for col in x.chunks_exact_mut(B) {
            let xj = col[j];
            if xj != 0.0 {
                for (xi, l) in col[j + 1..].iter_mut().zip(multipliers) {
                    *xi -= l * xj;
                }
            }
        }
    }
    for j in (0..B).rev() {
        let (above, reciprocal) = (&m[j * B..j * B + j], m[j * B + j]);
        for col in x.chunks_exact_mut(B) {
            col[j] *= reciprocal;
            let xj = col[j];
            for (xi, u) in col[..j].iter_mut().zip(above) {
                *xi -= u * xj;
            }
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
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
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
            dense
                .view_mut((k * B, k * B), (B, B))
                .copy_from(&sys.diagonal[k]);
            if k > 0 {
                dense
                    .view_mut((k * B, (k - 1) * B), (B, B))
                    .copy_from(&sys.lower[k]);
            }
            if k + 1 < n {
                dense
                    .view_mut((k * B, (k + 1) * B), (B, B))
                    .copy_from(&sys.upper[k]);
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
