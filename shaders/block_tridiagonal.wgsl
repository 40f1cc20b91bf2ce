// Twins of src/solver/block_tridiagonal.rs: the block-Thomas factor and solve with the same
// partial pivoting, loop order and sparsity (lower blocks nonzero only in the V, Ω, g columns,
// upper blocks only in the F, M columns: `with_sparsity(VELOCITY..NODE_DOF, FORCE..VELOCITY)`).
//
// The matrices live in the lane's work memory (rotor.wgsl's `work_get`/`work_set`, structure of
// arrays), so the twins take component offsets where the Rust takes `&mut`: a 15×15 block is
// column-major from its offset (entry (i, j) at `j·15 + i`, as nalgebra stores it), block k of
// a band at `band + 225·k`, the 15 pivots of block k at `pivots + 15·k` (as f64).


// In-place LU with partial pivoting (P·A = L·U, unit L, 1/U_jj on the diagonal); false for a
// singular or non-finite matrix. The inner loops run over all 15 rows with a guard instead of
// from j: constant trip counts let the driver unroll them, and llvmpipe counts every loop pass
// of an invocation against one budget of 65 535 (docs/gpu.md). The operations and their order
// are the Rust's.
fn lu_factor(a: u32, pivots: u32) -> bool {
    for (var j = 0u; j < BLOCK; j++) {
        var p = j;
        var best: real = 0.0;
        for (var i = 0u; i < BLOCK; i++) {
            let v = abs(work_get(a + j * BLOCK + i));
            if i >= j && v > best {
                p = i;
                best = v;
            }
        }
        if !(best > 0.0 && best <= REAL_MAX) {
            return false;
        }
        work_set(pivots + j, real(p));
        if p != j {
            for (var c = 0u; c < BLOCK; c++) {
                let t = work_get(a + c * BLOCK + p);
                work_set(a + c * BLOCK + p, work_get(a + c * BLOCK + j));
                work_set(a + c * BLOCK + j, t);
            }
        }
        let inv = 1.0 / work_get(a + j * BLOCK + j);
        work_set(a + j * BLOCK + j, inv);
        for (var i = 0u; i < BLOCK; i++) {
            if i > j {
                work_set(a + j * BLOCK + i, work_get(a + j * BLOCK + i) * inv);
            }
        }
        for (var c = 0u; c < BLOCK; c++) {
            let u = work_get(a + c * BLOCK + j);
            if c > j && u != 0.0 {
                for (var i = 0u; i < BLOCK; i++) {
                    if i > j {
                        work_set(a + c * BLOCK + i, work_get(a + c * BLOCK + i) - work_get(a + j * BLOCK + i) * u);
                    }
                }
            }
        }
    }
    return true;
}

// Solves A·x = b in place with the factors of lu_factor (inner loops guarded, as there).
fn lu_solve(lu: u32, pivots: u32, b: ptr<function, NodeValues>) {
    for (var j = 0u; j < BLOCK; j++) {
        let p = u32(work_get(pivots + j));
        let t = (*b)[j];
        (*b)[j] = (*b)[p];
        (*b)[p] = t;
    }
    for (var j = 0u; j < BLOCK; j++) {
        let xj = (*b)[j];
        if xj != 0.0 {
            for (var i = 0u; i < BLOCK; i++) {
                if i > j {
                    (*b)[i] -= work_get(lu + j * BLOCK + i) * xj;
                }
            }
        }
    }
    for (var jj = 0u; jj < BLOCK; jj++) {
        let j = BLOCK - 1u - jj;
        (*b)[j] *= work_get(lu + j * BLOCK + j);
        let xj = (*b)[j];
        for (var i = 0u; i < BLOCK; i++) {
            if i < j {
                (*b)[i] -= work_get(lu + j * BLOCK + i) * xj;
            }
        }
    }
}

// BlockTridiagonal::factor over `blocks` blocks.
fn block_factor(lower: u32, diagonal: u32, upper: u32, pivots: u32, blocks: u32) -> bool {
    for (var k = 0u; k < blocks; k++) {
        let d = diagonal + k * BLOCK_ENTRIES;
        if k > 0u {
            let l = lower + k * BLOCK_ENTRIES;
            let x = upper + (k - 1u) * BLOCK_ENTRIES;
            for (var j = 0u; j < UPPER_COLUMNS_END; j++) {
                for (var m = LOWER_COLUMNS_START; m < BLOCK; m++) {
                    let a = -work_get(x + j * BLOCK + m);
                    for (var i = 0u; i < BLOCK; i++) {
                        work_set(d + j * BLOCK + i, a * work_get(l + m * BLOCK + i) + work_get(d + j * BLOCK + i));
                    }
                }
            }
        }
        if !lu_factor(d, pivots + k * BLOCK) {
            return false;
        }
        if k + 1u < blocks {
            let u = upper + k * BLOCK_ENTRIES;
            for (var j = 0u; j < UPPER_COLUMNS_END; j++) {
                var col: NodeValues;
                for (var i = 0u; i < BLOCK; i++) {
                    col[i] = work_get(u + j * BLOCK + i);
                }
                lu_solve(d, pivots + k * BLOCK, &col);
                for (var i = 0u; i < BLOCK; i++) {
                    work_set(u + j * BLOCK + i, col[i]);
                }
            }
        }
    }
    return true;
}

// BlockTridiagonal::solve_factored, in place on the right-hand side at `rhs` (block k at
// `rhs + 15·k`).
fn block_solve_factored(lower: u32, diagonal: u32, upper: u32, pivots: u32, blocks: u32, rhs: u32) {
    for (var k = 0u; k < blocks; k++) {
        var x: NodeValues;
        for (var i = 0u; i < BLOCK; i++) {
            x[i] = work_get(rhs + k * BLOCK + i);
        }
        if k > 0u {
            let l = lower + k * BLOCK_ENTRIES;
            for (var m = LOWER_COLUMNS_START; m < BLOCK; m++) {
                let a = -work_get(rhs + (k - 1u) * BLOCK + m);
                for (var i = 0u; i < BLOCK; i++) {
                    x[i] = a * work_get(l + m * BLOCK + i) + x[i];
                }
            }
        }
        lu_solve(diagonal + k * BLOCK_ENTRIES, pivots + k * BLOCK, &x);
        for (var i = 0u; i < BLOCK; i++) {
            work_set(rhs + k * BLOCK + i, x[i]);
        }
    }
    for (var kk = 1u; kk < blocks; kk++) {
        let k = blocks - 1u - kk;
        let u = upper + k * BLOCK_ENTRIES;
        for (var j = 0u; j < UPPER_COLUMNS_END; j++) {
            let a = -work_get(rhs + (k + 1u) * BLOCK + j);
            for (var i = 0u; i < BLOCK; i++) {
                work_set(rhs + k * BLOCK + i, a * work_get(u + j * BLOCK + i) + work_get(rhs + k * BLOCK + i));
            }
        }
    }
}
