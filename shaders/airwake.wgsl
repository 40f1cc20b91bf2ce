// Twins of src/physics/airwake.rs (`Airwake::velocity` for every model, docs/environment.md)
// and of the turbulence sampling of src/physics/turbulence.rs (`Turbulence::at`, `frozen`): the
// generated series is packed, not regenerated. Needs `aero_data` (see aero.wgsl);
// `pack_airwake` (src/batch/gpu/aero.rs) writes the block at `airwake`, offsets inside it
// relative to its start (docs/gpu-aero.md).
// The ship state enters as its C^SI (`ShipState::rotation_si`) and attitude (roll, pitch, yaw).
// #import linalg
// #import math
// #import aero

// Grid: origin, 1/spacing, counts, hub (3 each), then the values (x slowest, z fastest).
// Turbulence block: time step, samples n, 1/Ū, then n × (u, v, w).

fn aero_vec3(at: u32) -> Vec3 {
    return Vec3(aero_data[at], aero_data[at + 1u], aero_data[at + 2u]);
}

// `Crossflow::velocity` (the substitute for Wall's airwake): parameters at `cf` = the airwake's
// AIRWAKE_MODEL.
fn crossflow_velocity(cf: u32, v: real, wod: real, ship_speed: real, p: Vec3, rotation_si: Mat3, attitude_rad: Vec3, toward: vec2<real>) -> Vec3 {
    let inv_h = aero_data[cf];
    let deck_roll_rad = aero_data[cf + 1u];
    let q = cf + 2u; // CrossflowSpec in field order
    // −v cos ψ = v·toward.x and v sin ψ = v·toward.y exactly (toward = (−cos ψ, sin ψ)).
    let vs = rotation_si * Vec3(v * toward.x, v * toward.y, 0.0);
    let axial = vs.x - ship_speed;
    let beam = v * sin_cos(wod + attitude_rad.z).x;
    let side = select(real(1.0), -1.0, beam < 0.0);
    let roll_w = (-side * (attitude_rad.x + deck_roll_rad)) * AERO_DEG;
    let eta = max((side * (aero_data[q + 3u] + p.y) + aero_data[q + 1u]) * inv_h, 0.0);
    let zeta = max((aero_data[q + 2u] + p.z) * inv_h, 0.0);
    let deficit = max(aero_data[q + 8u] - aero_data[q + 9u] * roll_w, 0.0);
    let delta = aero_data[q + 10u] + aero_data[q + 11u] * eta;
    let lateral = 1.0 - deficit * exp_f64(-zeta / delta);
    let up = max(aero_data[q + 5u] - aero_data[q + 6u] * roll_w, 0.0);
    let down = aero_data[q + 7u] * max(roll_w, 0.0);
    let zr = zeta / aero_data[q + 13u];
    let bump = zr * exp_f64(1.0 - zr);
    let vertical = up * exp_f64(-eta / aero_data[q + 12u]) * bump - down;
    let b = abs(beam);
    return Vec3(axial, side * b * lateral, b * vertical);
}

fn grid_value(g: u32, ny: u32, nz: u32, i: u32, j: u32, k: u32) -> Vec3 {
    return aero_vec3(g + GRID_VALUES + 3u * ((i * ny + j) * nz + k));
}

// `Grid::velocity`: trilinear, clamped to the grid's box; the corners summed in Rust's order.
fn grid_velocity(g: u32, p: Vec3) -> Vec3 {
    var idx: vec3<u32>;
    var frac: Vec3;
    var step: vec3<u32>;
    for (var a = 0u; a < 3u; a++) {
        let n = u32(aero_data[g + GRID_COUNT + a]);
        let x = clamp((aero_data[g + GRID_HUB + a] + p[a] - aero_data[g + GRID_ORIGIN + a])
            * aero_data[g + GRID_INV_SPACING + a], 0.0, real(n - 1u));
        let i = min(u32(floor(x)), max(n, 2u) - 2u);
        idx[a] = i;
        frac[a] = select(0.0, x - real(i), n > 1u);
        step[a] = select(0u, 1u, n > 1u);
    }
    let ny = u32(aero_data[g + GRID_COUNT + 1u]);
    let nz = u32(aero_data[g + GRID_COUNT + 2u]);
    let w0 = vec2<real>(1.0 - frac.x, frac.x);
    let w1 = vec2<real>(1.0 - frac.y, frac.y);
    let w2 = vec2<real>(1.0 - frac.z, frac.z);
    let i0 = idx.x;
    let i1 = idx.x + step.x;
    let j0 = idx.y;
    let j1 = idx.y + step.y;
    let k0 = idx.z;
    let k1 = idx.z + step.z;
    var out = Vec3(0.0);
    out += w0.x * w1.x * w2.x * grid_value(g, ny, nz, i0, j0, k0);
    out += w0.x * w1.x * w2.y * grid_value(g, ny, nz, i0, j0, k1);
    out += w0.x * w1.y * w2.x * grid_value(g, ny, nz, i0, j1, k0);
    out += w0.x * w1.y * w2.y * grid_value(g, ny, nz, i0, j1, k1);
    out += w0.y * w1.x * w2.x * grid_value(g, ny, nz, i1, j0, k0);
    out += w0.y * w1.x * w2.y * grid_value(g, ny, nz, i1, j0, k1);
    out += w0.y * w1.y * w2.x * grid_value(g, ny, nz, i1, j1, k0);
    out += w0.y * w1.y * w2.y * grid_value(g, ny, nz, i1, j1, k1);
    return out;
}

// `Turbulence::at`: linear between samples, periodic in the record.
fn turbulence_at(turb: u32, t_s: real) -> Vec3 {
    let n = aero_data[turb + TURBULENCE_SAMPLES];
    let x = t_s / aero_data[turb + TURBULENCE_TIME_STEP];
    let i0 = floor(x);
    let frac = x - i0;
    // rem_euclid(i0, n) in exact integer-valued f64 arithmetic, corrected for floor's rounding.
    var r = i0 - n * floor(i0 / n);
    r = select(r, r + n, r < 0.0);
    r = select(r, r - n, r >= n);
    let i = u32(r);
    let j = select(i + 1u, 0u, i + 1u == u32(n));
    let a = aero_vec3(turb + TURBULENCE_DATA + 3u * i);
    let b = aero_vec3(turb + TURBULENCE_DATA + 3u * j);
    return a + frac * (b - a);
}

// `Turbulence::frozen`: the history delayed by the along-wind distance over Ū.
fn turbulence_frozen(turb: u32, t_s: real, along_wind_m: real) -> Vec3 {
    return turbulence_at(turb, t_s - along_wind_m * aero_data[turb + TURBULENCE_INV_MEAN_SPEED]);
}

// `Airwake::velocity`: the air velocity in S at `point_m` (from the hub, in S) at `t_s`.
fn airwake_velocity(airwake: u32, t_s: real, point_m: Vec3, rotation_si: Mat3, attitude_rad: Vec3) -> Vec3 {
    let kind = u32(aero_data[airwake + AIRWAKE_KIND]);
    let toward = vec2<real>(aero_data[airwake + AIRWAKE_TOWARD], aero_data[airwake + AIRWAKE_TOWARD + 1u]);
    let wx = toward.x;
    let wy = toward.y;
    let v = aero_data[airwake + AIRWAKE_WIND];
    let ship_speed = aero_data[airwake + AIRWAKE_SHIP_SPEED];
    let inv_radius = aero_data[airwake + AIRWAKE_INV_RADIUS];
    let m = airwake + AIRWAKE_MODEL;
    var out: Vec3;
    if kind == AIRWAKE_PATTERN {
        let s = (point_m.x * wx + point_m.y * wy) * inv_radius;
        let windward = select(real(0.0), 1.0, s < 0.0);
        out = Vec3(v * wx - ship_speed, v * wy,
            aero_data[m] + aero_data[m + 1u] * s + aero_data[m + 2u] * windward);
    } else if kind == AIRWAKE_SHIP_LINEAR {
        // Eq. 9.13, the linear pattern along the local wind, weighted per Eq. 9.16; the model
        // block's κ carries the gust sign (GustSign::windward_edge).
        let vs = rotation_si * Vec3(v * wx, v * wy, 0.0);
        let hx = vs.x - ship_speed;
        let hy = vs.y;
        let h = sqrt(hx * hx + hy * hy);
        let inv_h = select(0.0, 1.0 / h, h > 0.0);
        let w = select(abs(hy) * inv_h, -hy * inv_h,
            u32(aero_data[m + 1u]) == GUST_WEIGHT_LITERAL_EQ_9_16);
        let pattern = -aero_data[m] * (point_m.x * hx + point_m.y * hy) * inv_radius;
        out = Vec3(hx, hy, pattern * w + vs.z);
    } else if kind == AIRWAKE_CROSSFLOW {
        out = crossflow_velocity(m, v, aero_data[airwake + AIRWAKE_WOD], ship_speed, point_m,
            rotation_si, attitude_rad, toward);
    } else {
        out = grid_velocity(airwake, point_m);
    }
    let turb = u32(aero_data[airwake + AIRWAKE_TURBULENCE]);
    if turb != 0u {
        let along = point_m.x * wx + point_m.y * wy;
        let uvw = turbulence_frozen(airwake + turb, t_s, along);
        out += Vec3(uvw.x * wx - uvw.y * wy, uvw.x * wy + uvw.y * wx, uvw.z);
    }
    return out * airwake_onset_factor(airwake, t_s);
}

// `Airwake::onset_factor`: the half-cosine the wind comes up by.
fn airwake_onset_factor(airwake: u32, t_s: real) -> real {
    let onset = aero_data[airwake + AIRWAKE_ONSET];
    if t_s < onset {
        return 0.5 * (1.0 - sin_cos(AERO_PI * t_s / onset).y);
    }
    return 1.0;
}
