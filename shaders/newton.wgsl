// Twin of src/solver/newton.rs `solve` as the rotor kernel runs it: modified Newton with
// per-block scales, one pass per stage (`newton_pass`), its progress kept in the lane's control
// block between dispatches (`save_progress`, `load_progress`). Part of the rotor kernel.

// Scale entry of block k: the hub's (block 0) or the beam's.
fn scale_of(which: u32, k: u32, i: u32) -> real {
    return lane_const(which + select(NODE_DOF, 0u, k == 0u) + i);
}

// scaled_norm of the residual with the row scales, the reciprocal equation scales (NaN counts
// as ∞).
fn residual_norm() -> real {
    var m: real = 0.0;
    for (var k = 0u; k < blocks_count(); k++) {
        for (var i = 0u; i < NODE_DOF; i++) {
            let x = abs(work_get(work_residual() + k * NODE_DOF + i) * scale_of(LANE_ROWS, k, i));
            if !(x <= REAL_MAX) {
                m = BIG;
            } else {
                m = min(max(m, x), BIG);
            }
        }
    }
    return m;
}

// BlockTridiagonal::scale with R = 1/equation, C = unknown.
fn scale_jacobian() {
    let nb = blocks_count();
    for (var k = 0u; k < nb; k++) {
        for (var c = 0u; c < NODE_DOF; c++) {
            for (var r = 0u; r < NODE_DOF; r++) {
                let row = scale_of(LANE_ROWS, k, r);
                let at = k * BLOCK_ENTRIES + c * BLOCK + r;
                work_set(work_diagonal() + at, work_get(work_diagonal() + at) * (row * scale_of(LANE_UNKNOWN, k, c)));
                if k > 0u {
                    work_set(work_lower() + at, work_get(work_lower() + at) * (row * scale_of(LANE_UNKNOWN, k - 1u, c)));
                }
                if k + 1u < nb {
                    work_set(work_upper() + at, work_get(work_upper() + at) * (row * scale_of(LANE_UNKNOWN, k + 1u, c)));
                }
            }
        }
    }
}

struct NewtonOutcome {
    converged: bool,
    iterations: u32,
    residual: real,
    increment: real,
}

fn newton_met(o: NewtonOutcome) -> bool {
    return o.increment <= lane_const(LANE_TOLERANCE) && o.residual <= lane_const(LANE_RESIDUAL_TOLERANCE);
}

// newton::solve between two assemblies. `phase` 0 is an iteration's first assembly, 1 the
// Jacobian the iteration then needs, 2 the final residual.
struct NewtonProgress {
    outcome: NewtonOutcome,
    factored: bool,
    previous_increment: real,
    it: u32,
    phase: u32,
    stale: bool,
    assembled: bool,
}

// solve_in's start for a step of `dt`: from the factors the last converged step left in the
// bands if it had the same Δt (NewtonWorkspace::prepare_step).
fn newton_start(dt: real) -> NewtonProgress {
    let max_iterations = u32(lane_const(LANE_MAX_ITERATIONS));
    let factored = work_get(work_factors()) == dt;
    return NewtonProgress(NewtonOutcome(false, 0u, BIG, BIG), factored, BIG, 1u,
        select(0u, 2u, max_iterations < 1u), false, false);
}

// solve_in's end: the factors stay for the next step of the same Δt only after a converged
// modified-Newton solve. Its retries are the host's: a failed solve from kept factors is asked
// again (the bands then hold none), a failed modified solve again by full Newton.
fn newton_end(p: NewtonProgress, reuse: bool, dt: real) {
    let keep = p.factored && p.outcome.converged && reuse;
    work_set(work_factors(), select(0.0, dt, keep));
}

// One pass of newton::solve on the lane's work memory: one assembly and what follows it up to
// the next (the factorization, the solve and the update). True when the solve has ended, with
// its outcome in `p`. Written around one call of `assemble` (Mesa inlines every call, and the
// assembly is most of the kernel).
fn newton_pass(level: ptr<function, RotorLevel>, p: ptr<function, NewtonProgress>, reuse: bool) -> bool {
    let nb = blocks_count();
    let max_iterations = u32(lane_const(LANE_MAX_ITERATIONS));
    let tolerance = lane_const(LANE_TOLERANCE);
    if (*p).phase == 0u {
        (*p).stale = !(*p).factored || !reuse
            || ((*p).previous_increment < BIG
                && (*p).outcome.increment > REFRESH_RATIO * (*p).previous_increment);
        (*p).assembled = (*p).stale && (*p).outcome.increment > tolerance;
    }
    assemble(level, (*p).phase == 1u || ((*p).phase == 0u && (*p).assembled));
    if (*p).phase == 2u {
        (*p).outcome.residual = residual_norm();
        (*p).outcome.converged = newton_met((*p).outcome);
        return true;
    }
    if (*p).phase == 0u {
        (*p).outcome.residual = residual_norm();
        if !((*p).outcome.residual < BIG) {
            return true;
        }
        if newton_met((*p).outcome) {
            (*p).outcome.converged = true;
            return true;
        }
        (*p).outcome.iterations = (*p).it;
        if (*p).stale && !(*p).assembled {
            (*p).phase = 1u;
            (*p).assembled = true;
            return false;
        }
    }
    (*p).phase = 0u;
    if (*p).stale {
        (*p).factored = false;
        scale_jacobian();
        if !block_factor(work_lower(), work_diagonal(), work_upper(), work_pivots(), nb) {
            (*p).outcome.increment = BIG;
            return true;
        }
        (*p).factored = true;
    }
    for (var k = 0u; k < nb; k++) {
        for (var i = 0u; i < NODE_DOF; i++) {
            work_set(work_delta() + k * NODE_DOF + i,
                -(work_get(work_residual() + k * NODE_DOF + i) * scale_of(LANE_ROWS, k, i)));
        }
    }
    block_solve_factored(work_lower(), work_diagonal(), work_upper(), work_pivots(), nb, work_delta());
    (*p).previous_increment = select((*p).outcome.increment, BIG, (*p).assembled);
    var increment: real = 0.0;
    for (var k = 0u; k < nb; k++) {
        for (var i = 0u; i < NODE_DOF; i++) {
            let d = work_get(work_delta() + k * NODE_DOF + i);
            if !(abs(d) <= REAL_MAX) {
                increment = BIG;
            } else {
                increment = min(max(increment, abs(d)), BIG);
            }
            work_set(k * NODE_DOF + i, work_get(k * NODE_DOF + i) + d * scale_of(LANE_UNKNOWN, k, i));
        }
    }
    (*p).outcome.increment = increment;
    if !(increment < BIG) {
        return true;
    }
    (*p).it += 1u;
    if (*p).it > max_iterations {
        (*p).phase = 2u;
    }
    return false;
}

fn flag(b: bool) -> real {
    return select(real(0.0), 1.0, b);
}

fn save_progress(p: NewtonProgress) {
    var v = array<real, CONTROL_PROGRESS_LEN>(flag(p.outcome.converged), real(p.outcome.iterations), p.outcome.residual,
        p.outcome.increment, flag(p.factored), p.previous_increment, real(p.it), real(p.phase),
        flag(p.stale), flag(p.assembled));
    for (var i = 0u; i < CONTROL_PROGRESS_LEN; i++) {
        control_set(CONTROL_PROGRESS + i, v[i]);
    }
}

fn load_progress() -> NewtonProgress {
    var v: array<real, CONTROL_PROGRESS_LEN>;
    for (var i = 0u; i < CONTROL_PROGRESS_LEN; i++) {
        v[i] = control_get(CONTROL_PROGRESS + i);
    }
    return NewtonProgress(NewtonOutcome(v[0] != 0.0, u32(v[1]), v[2], v[3]), v[4] != 0.0, v[5],
        u32(v[6]), u32(v[7]), v[8] != 0.0, v[9] != 0.0);
}
