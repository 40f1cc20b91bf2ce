// Twins of src/physics/aero/ (Ch. 5, App. D; docs/aerodynamics.md): the static airfoil curves
// (`airfoil.rs`, user tables of `table.rs`), the Wagner–Jones and apparent-mass updates
// (`unsteady.rs`), Leishman–Beddoes (`dynamic_stall.rs`) and `section_loads` (`mod.rs`).
// Needs a kernel that declares
// `var<storage, read> aero_data: array<real>`: airfoils and load-model options are packed there
// by src/batch/gpu/aero.rs (`pack_airfoil`, `pack_aero_config`) and passed as `base` offsets;
// offsets inside a block are relative to its start (docs/gpu-aero.md has the layouts).
// #import linalg
// #import math

// f64::to_degrees / to_radians multiply by these (180/π and π/180 rounded once).
const AERO_DEG: real = 57.29577951308232;
const AERO_RAD: real = 0.017453292519943295;
const AERO_PI: real = 3.141592653589793;
const AERO_TWO_PI: real = 6.283185307179586;
const V_MIN_M_S: real = 1e-3;

// Airfoil block: kind, then the fit options or the table's counts, then the table data.

// Load-model block (`AeroConfig`).

// App. D.1: the 64A010 lift slope in 1/deg (4.8701·π/180) and stall angle.
const A_64A010_PER_DEG: real = 0.08499927990137583;
const ALPHA_L_64A010_DEG: real = 10.0;
const REVERSE_SLOPE_PER_DEG: real = 0.1;
const K3: real = 0.00066;
const K4: real = 2.54;
// L-B windows' half-width, 20° in rad.
const WINDOW_RAD: real = 0.3490658503988659;

struct Coefficients {
    cl: real,
    cd: real,
    cm: real,
}

struct Angle {
    rad: real,
    sin: real,
    cos: real,
}

struct MachConstants {
    a: real,
    alpha_l: real,
    k1: real,
    k2: real,
    alpha_d: real,
}

struct FitOptions {
    cd0: real,
    reverse_lift_end_deg: real,
    literal_cm: bool,
}

struct TableProperties {
    forward_slope_per_rad: real,
    reverse_slope_per_rad: real,
    stall_angle_rad: real,
}

struct SectionGeometry {
    chord_m: real,
    quarter_chord_m: real,
    three_quarter_chord_m: real,
    air_density_kg_m3: real,
    speed_of_sound_m_s: real,
}

struct SectionLoads {
    force_per_length_n_m: Vec3,
    moment_per_length_nm_m: Vec3,
    alpha_rad: real,
    mach: real,
    cl: real,
    cd: real,
    cm: real,
}

// The Rust `AeroState`, field for field.
struct AeroState {
    started: real,
    v_flow_prev: real,
    w_prev: real,
    x_lag: real,
    y_lag: real,
    w0_prev: real,
    pitch_rate_prev: real,
    alpha_prev: real,
    cn_prev: real,
    d_p: real,
    f_prev: real,
    d_f: real,
    cv_prev: real,
    cn_vortex: real,
    tau_v: real,
    le_separated: real,
    fully_separated: real,
}

// AeroState from its fields in order (as the host packs it, `bytemuck` of the Rust struct).
fn aero_state_from(v: array<real, AERO_STATE_COMPONENTS>) -> AeroState {
    return AeroState(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11],
        v[12], v[13], v[14], v[15], v[16]);
}

// AeroState's fields in order.
fn aero_state_values(a: AeroState) -> array<real, AERO_STATE_COMPONENTS> {
    return array<real, AERO_STATE_COMPONENTS>(a.started, a.v_flow_prev, a.w_prev, a.x_lag, a.y_lag,
        a.w0_prev, a.pitch_rate_prev, a.alpha_prev, a.cn_prev, a.d_p, a.f_prev, a.d_f, a.cv_prev,
        a.cn_vortex, a.tau_v, a.le_separated, a.fully_separated);
}

struct LbConstants {
    t_p: real,
    s1: real,
    s2: real,
    alpha2: real,
    d_alpha1: real,
    t_f: real,
    k0: real,
    k1: real,
    k2: real,
    m: real,
    t_v: real,
    eta: real,
    t_vl: real,
    tau_v_rate: real,
    cn1_given: bool,
    cn1: real,
}

fn aero_flag(at: u32) -> bool {
    return aero_data[at] > 0.5;
}

// `SectionGeometry` packed by `pack_section_geometry` at `base`.
fn load_section_geometry(base: u32) -> SectionGeometry {
    return SectionGeometry(aero_data[base], aero_data[base + 1u], aero_data[base + 2u],
        aero_data[base + 3u], aero_data[base + 4u]);
}

fn load_lb_constants(config: u32) -> LbConstants {
    let b = config + CONFIG_LB;
    return LbConstants(aero_data[b], aero_data[b + 1u], aero_data[b + 2u], aero_data[b + 3u],
        aero_data[b + 4u], aero_data[b + 5u], aero_data[b + 6u], aero_data[b + 7u],
        aero_data[b + 8u], aero_data[b + 9u], aero_data[b + 10u], aero_data[b + 11u],
        aero_data[b + 12u], aero_data[b + 13u], aero_flag(b + 14u), aero_data[b + 15u]);
}

// ------------------------------------------------------------------------------------------
// airfoil.rs

// Eq. 5.2.
fn mach_constants(mach: real) -> MachConstants {
    let m = clamp(mach, 0.0, 0.95);
    return MachConstants(
        0.1 / sqrt(1.0 - m * m) - 0.01 * m,
        15.0 - 16.0 * m,
        0.0233 + 0.342 * pow_f64(m, 7.15),
        2.05 - 0.95 * m,
        17.0 - 23.4 * m,
    );
}

// `Angle::wrapped_deg`: degrees in [0, 360).
fn wrapped_deg(rad: real) -> real {
    let d = rad * AERO_DEG;
    return d - 360.0 * floor(d / 360.0);
}

fn excess_pow(x: real, x0: real, p: real) -> real {
    return pow_f64(max(x - x0, 0.0), p);
}

fn flat_plate_lift(alpha: Angle) -> real {
    return 2.3 * alpha.sin * alpha.cos;
}

// Eq. 5.3 rows 161–201; `otherwise` (the flat-plate lift) outside them.
fn reverse_lift(deg: real, o: FitOptions, otherwise: real) -> real {
    if deg < 161.0 {
        return otherwise;
    } else if deg < 173.0 {
        return -0.7;
    } else if deg < 187.0 {
        return REVERSE_SLOPE_PER_DEG * (deg - 180.0);
    } else if deg < o.reverse_lift_end_deg {
        return 0.7;
    }
    return otherwise;
}

// Eq. 5.3, NACA 0012; the two attached rows share one evaluation (x and its sign).
fn lift_0012(deg: real, alpha: Angle, mc: MachConstants, o: FitOptions) -> real {
    if deg < 20.0 || deg >= 340.0 {
        let mirrored = deg >= 340.0;
        let x = select(deg, 360.0 - deg, mirrored);
        let attached = mc.a * x - mc.k1 * excess_pow(x, mc.alpha_l, mc.k2);
        return select(attached, -attached, mirrored);
    }
    return reverse_lift(deg, o, flat_plate_lift(alpha));
}

// App. D.1, NACA 64A010.
fn lift_64a010(deg: real, alpha: Angle, o: FitOptions) -> real {
    if deg <= ALPHA_L_64A010_DEG {
        return A_64A010_PER_DEG * deg;
    } else if deg >= 360.0 - ALPHA_L_64A010_DEG {
        return -A_64A010_PER_DEG * (360.0 - deg);
    }
    return reverse_lift(deg, o, flat_plate_lift(alpha));
}

// Eqs 5.4–5.5.
fn drag_prouty(deg: real, alpha: Angle, mc: MachConstants, o: FitOptions) -> real {
    if deg < 20.0 || deg >= 340.0 {
        let x = select(deg, 360.0 - deg, deg >= 340.0);
        let x2 = x * x;
        return o.cd0 + (65.8 * x2 - 0.226 * x2 * x2 + 0.0046 * x2 * x2 * x2) * 1e-6
            + K3 * excess_pow(x, mc.alpha_d, K4);
    }
    return 1.03 - 1.02 * (alpha.cos * alpha.cos - alpha.sin * alpha.sin);
}

fn moment_forward_stall(deg: real) -> real {
    return 4.69e-5 * deg * deg - 1.17e-2 * deg + 0.133;
}

fn moment_aft_stall(deg: real) -> real {
    return -4.69e-5 * deg * deg + 2.20e-2 * deg - 1.98;
}

fn moment_reverse(deg: real) -> real {
    return 0.05 * (deg - 180.0);
}

// Eq. 5.6 with the 120–172° and 188–240° rows per `CmReverseFit`.
fn moment_prouty(deg: real, o: FitOptions) -> real {
    if deg < 12.0 || deg >= 348.0 {
        return 0.0;
    } else if deg < 120.0 {
        return moment_forward_stall(deg);
    } else if deg < 172.0 {
        if o.literal_cm {
            let d2 = deg * deg;
            return -4.23e-7 * d2 * d2 + 2.36e-4 * d2 * deg - 4.98e-2 * d2 + 4.52 * deg
                - 155.46;
        }
        let t = (deg - 120.0) / 52.0;
        let far = moment_forward_stall(120.0);
        let rev = moment_reverse(172.0);
        return far + (rev - far) * t * t * t;
    } else if deg < 188.0 {
        return moment_reverse(deg);
    } else if deg < 240.0 {
        if o.literal_cm {
            let d2 = deg * deg;
            return 2.16e-7 * d2 * d2 - 1.96e-4 * d2 * deg + 6.64e-2 * d2 - 9.96 * deg
                + 556.78;
        }
        let t = (240.0 - deg) / 52.0;
        let far = moment_aft_stall(240.0);
        let rev = moment_reverse(188.0);
        return far + (rev - far) * t * t * t;
    }
    return moment_aft_stall(deg);
}

// `Airfoil::coefficients_at`.
fn airfoil_coefficients_at(airfoil: u32, alpha: Angle, mach: real) -> Coefficients {
    let kind = u32(aero_data[airfoil + AIRFOIL_KIND]);
    if kind == AIRFOIL_TABLE {
        return table_coefficients(airfoil, alpha.rad, mach);
    }
    let o = FitOptions(aero_data[airfoil + AIRFOIL_CD0],
        aero_data[airfoil + AIRFOIL_REVERSE_LIFT_END_DEG], aero_flag(airfoil + AIRFOIL_CM_REVERSE_FIT));
    let mc = mach_constants(mach);
    let deg = wrapped_deg(alpha.rad);
    var cl: real;
    if kind == AIRFOIL_NACA0012 {
        cl = lift_0012(deg, alpha, mc, o);
    } else {
        cl = lift_64a010(deg, alpha, o);
    }
    return Coefficients(cl, drag_prouty(deg, alpha, mc, o), moment_prouty(deg, o));
}

// `Airfoil::coefficients`.
fn airfoil_coefficients(airfoil: u32, alpha_rad: real, mach: real) -> Coefficients {
    let sc = sin_cos(alpha_rad);
    return airfoil_coefficients_at(airfoil, Angle(alpha_rad, sc.x, sc.y), mach);
}

// `Airfoil::attached_slope_per_rad`.
fn attached_slope_per_rad(airfoil: u32, mach: real) -> real {
    let kind = u32(aero_data[airfoil + AIRFOIL_KIND]);
    if kind == AIRFOIL_TABLE {
        return table_properties(airfoil, mach).forward_slope_per_rad;
    } else if kind == AIRFOIL_NACA64A010 {
        return A_64A010_PER_DEG * AERO_DEG;
    }
    return mach_constants(mach).a * AERO_DEG;
}

// `Airfoil::reverse_slope_per_rad`.
fn reverse_slope_per_rad(airfoil: u32, mach: real) -> real {
    if u32(aero_data[airfoil + AIRFOIL_KIND]) == AIRFOIL_TABLE {
        return table_properties(airfoil, mach).reverse_slope_per_rad;
    }
    return REVERSE_SLOPE_PER_DEG * AERO_DEG;
}

// `Airfoil::stall_angle_rad`.
fn stall_angle_rad(airfoil: u32, mach: real) -> real {
    let kind = u32(aero_data[airfoil + AIRFOIL_KIND]);
    if kind == AIRFOIL_TABLE {
        return table_properties(airfoil, mach).stall_angle_rad;
    }
    return select(real(0.2356), 0.1745, kind == AIRFOIL_NACA64A010);
}

// ------------------------------------------------------------------------------------------
// table.rs

struct Bracket {
    i: u32,
    t: real,
}

// `bracket` over the `n` sorted nodes at `nodes`: the interval holding x and the fraction in it
// (the end node with 0 outside); the interval by binary search (`partition_point`).
fn bracket(nodes: u32, n: u32, x: real) -> Bracket {
    if n < 2u || x <= aero_data[nodes] {
        return Bracket(0u, 0.0);
    }
    if x >= aero_data[nodes + n - 1u] {
        return Bracket(n - 1u, 0.0);
    }
    // First node > x, in (0, n − 1].
    var lo = 0u;
    var hi = n;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if aero_data[nodes + mid] <= x {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    let i = lo - 1u;
    let x0 = aero_data[nodes + i];
    return Bracket(i, (x - x0) / (aero_data[nodes + i + 1u] - x0));
}

// `x.rem_euclid(2π)`, exact (as Rust's) for |x| < 4π, the range the tables are read in (α and
// the L-B probes lie within ±(π + 0.2) of the first node, 0 or −π).
fn rem_euclid_two_pi(x: real) -> real {
    var r = x;
    if abs(x) >= 2.0 * AERO_TWO_PI {
        r = x - AERO_TWO_PI * trunc(x / AERO_TWO_PI);
    } else if x >= AERO_TWO_PI {
        r = x - AERO_TWO_PI;
    } else if x <= -AERO_TWO_PI {
        r = x + AERO_TWO_PI;
    }
    return select(r, r + AERO_TWO_PI, r < 0.0);
}

fn table_alphas(airfoil: u32) -> u32 {
    return u32(aero_data[airfoil + AIRFOIL_TABLE_ALPHAS]);
}

fn table_machs(airfoil: u32) -> u32 {
    return u32(aero_data[airfoil + AIRFOIL_TABLE_MACHS]);
}

// `AirfoilTable::at_row`.
fn table_at_row(airfoil: u32, im: u32, alpha_rad: real) -> Coefficients {
    let na = table_alphas(airfoil);
    let alphas = airfoil + AIRFOIL_HEADER;
    let a0 = aero_data[alphas];
    let a = a0 + rem_euclid_two_pi(alpha_rad - a0);
    let b = bracket(alphas, na, a);
    let row = alphas + na + table_machs(airfoil) + 3u * na * im;
    let p = row + 3u * b.i;
    let q = select(p, p + 3u, b.i + 1u < na);
    return Coefficients(
        aero_data[p] + b.t * (aero_data[q] - aero_data[p]),
        aero_data[p + 1u] + b.t * (aero_data[q + 1u] - aero_data[p + 1u]),
        aero_data[p + 2u] + b.t * (aero_data[q + 2u] - aero_data[p + 2u]),
    );
}

// `AirfoilTable::coefficients`: bilinear in α (wrapped) and Mach (clamped).
fn table_coefficients(airfoil: u32, alpha_rad: real, mach: real) -> Coefficients {
    let machs = airfoil + AIRFOIL_HEADER + table_alphas(airfoil);
    let m = bracket(machs, table_machs(airfoil), mach);
    let lo = table_at_row(airfoil, m.i, alpha_rad);
    if m.t == 0.0 {
        return lo;
    }
    let hi = table_at_row(airfoil, m.i + 1u, alpha_rad);
    return Coefficients(lo.cl + m.t * (hi.cl - lo.cl), lo.cd + m.t * (hi.cd - lo.cd),
        lo.cm + m.t * (hi.cm - lo.cm));
}

// `AirfoilTable::properties`: the derived constants, linear in Mach.
fn table_properties(airfoil: u32, mach: real) -> TableProperties {
    let na = table_alphas(airfoil);
    let nm = table_machs(airfoil);
    let machs = airfoil + AIRFOIL_HEADER + na;
    let derived = machs + nm + 3u * na * nm;
    let m = bracket(machs, nm, mach);
    let p = derived + 3u * m.i;
    let lo = TableProperties(aero_data[p], aero_data[p + 1u], aero_data[p + 2u]);
    if m.t == 0.0 {
        return lo;
    }
    let q = p + 3u;
    return TableProperties(lo.forward_slope_per_rad + m.t * (aero_data[q] - lo.forward_slope_per_rad),
        lo.reverse_slope_per_rad + m.t * (aero_data[q + 1u] - lo.reverse_slope_per_rad),
        lo.stall_angle_rad + m.t * (aero_data[q + 2u] - lo.stall_angle_rad));
}

// ------------------------------------------------------------------------------------------
// unsteady.rs

// Eqs 5.19–5.20.
fn deficiency(previous: real, amplitude: real, rate: real, ds: real, dw: real) -> real {
    let half = exp_f64(-0.5 * rate * ds);
    let full = half * half;
    return previous * full + amplitude * dw / 6.0 * (1.0 + 4.0 * half + full);
}

// Eqs 5.21–5.23: advances X, Y and returns α_eff.
fn effective_angle(state: ptr<function, AeroState>, v_flow: real, sin_alpha: real, cos_alpha: real, ds: real) -> real {
    let w = v_flow * sin_alpha;
    let dw = w - (*state).w_prev;
    (*state).x_lag = deficiency((*state).x_lag, 0.165, 0.0455, ds, dw);
    (*state).y_lag = deficiency((*state).y_lag, 0.335, 0.3, ds, dw);
    (*state).w_prev = w;
    let w_eff = w - (*state).x_lag - (*state).y_lag;
    return atan2_f64(w_eff, v_flow * cos_alpha);
}

struct ApparentMassInput {
    rho: real,
    chord_m: real,
    a_h: real,
    w0: real,
    u: real,
    pitch_rate: real,
    dt_s: real,
}

// Eq. 5.27: (normal force, quarter-chord moment) per length.
fn apparent_mass(state: ptr<function, AeroState>, inp: ApparentMassInput) -> vec2<real> {
    let started = (*state).started > 0.5 && inp.dt_s > 0.0;
    var w0_dot: real = 0.0;
    var theta_ddot: real = 0.0;
    if started {
        w0_dot = (inp.w0 - (*state).w0_prev) / inp.dt_s;
        theta_ddot = (inp.pitch_rate - (*state).pitch_rate_prev) / inp.dt_s;
    }
    (*state).w0_prev = inp.w0;
    (*state).pitch_rate_prev = inp.pitch_rate;
    let b = 0.5 * inp.chord_m;
    let pi_rho = AERO_PI * inp.rho;
    let lift = pi_rho * b * b * (w0_dot - b * inp.a_h * theta_ddot);
    let moment = -pi_rho * b * b * b
        * (0.5 * w0_dot + 0.5 * inp.u * inp.pitch_rate + b * (0.125 - 0.5 * inp.a_h) * theta_ddot);
    return vec2<real>(lift, moment);
}

// ------------------------------------------------------------------------------------------
// dynamic_stall.rs

// Eqs 5.30–5.31.
fn separation_point(abs_alpha: real, alpha1: real, lb: LbConstants) -> real {
    if abs_alpha <= alpha1 {
        return 1.0 - 0.3 * exp_f64((abs_alpha - alpha1) / lb.s1);
    }
    return 0.04 + 0.66 * exp_f64((alpha1 - abs_alpha) / lb.s2);
}

// The lagged increment of Eqs 5.29 and 5.33.
fn lag(d: real, x: real, x_prev: real, ds: real, t: real) -> real {
    let half = exp_f64(-0.5 * ds / t);
    return d * half * half + (x - x_prev) * half;
}

fn wrap_pi(a: real) -> real {
    return a - AERO_TWO_PI * ceil((a + AERO_PI) / AERO_TWO_PI) + AERO_TWO_PI;
}

// The mirrored section's angle in reverse flow (`to_reduced`).
fn reduced_angle(a: real, reverse: bool) -> real {
    return select(a, wrap_pi(a - AERO_PI), reverse);
}

struct LbInput {
    mach: real,
    alpha: real,
    alpha_eff: real,
    cn_nc: real,
    ds: real,
}

// `dynamic_stall::step`. Each airfoil curve is read once per branch taken in Rust: the
// critical-C_N probe (α1 forward, 180° + α2 reverse) and the final curve (the window centre's
// drag or Model A) are one call each at the angle Rust would read.
fn lb_step(airfoil: u32, lb: LbConstants, input: LbInput, state: ptr<function, AeroState>) -> Coefficients {
    let mach = input.mach;
    let alpha = input.alpha;
    let ds = input.ds;
    let first = (*state).started < 0.5;
    let reverse = abs(alpha) > 0.5 * AERO_PI;
    let alpha_r = reduced_angle(alpha, reverse);
    let alpha_e = reduced_angle(input.alpha_eff, reverse);
    let alpha_r_prev = select(reduced_angle((*state).alpha_prev, reverse), alpha_r, first);
    var slope: real;
    var alpha1: real;
    var probe: real;
    if reverse {
        slope = reverse_slope_per_rad(airfoil, mach);
        alpha1 = lb.alpha2;
        probe = AERO_PI + lb.alpha2;
    } else {
        slope = attached_slope_per_rad(airfoil, mach);
        alpha1 = stall_angle_rad(airfoil, mach);
        probe = alpha1;
    }
    let probe_cl = airfoil_coefficients(airfoil, probe, mach).cl;
    let cn1 = select(probe_cl, lb.cn1, lb.cn1_given && !reverse);
    let nc = select(input.cn_nc, -input.cn_nc, reverse);

    // Eqs 5.28–5.29.
    let cn_c = slope * alpha_e;
    let cn = cn_c + nc;
    let cn_prev = select((*state).cn_prev, cn, first);
    (*state).d_p = lag((*state).d_p, cn, cn_prev, ds, lb.t_p);
    (*state).cn_prev = cn;
    let cn_lag = cn - (*state).d_p;

    // Eqs 5.30–5.33, D.3–D.6.
    let unloading = abs(alpha_r) < abs(alpha_r_prev);
    let f_now = separation_point(abs(alpha_r), alpha1, lb);
    let d_alpha1 = select(0.0, lb.d_alpha1 * sqrt(sqrt(max(1.0 - f_now, 0.0))), unloading);
    let f_prime = separation_point(abs(cn_lag / slope), alpha1 - d_alpha1, lb);
    let f_prev = select((*state).f_prev, f_prime, first);
    (*state).d_f = lag((*state).d_f, f_prime, f_prev, ds, lb.t_f);
    (*state).f_prev = f_prime;
    let f2 = clamp(f_prime - (*state).d_f, 0.0, 1.0);
    let sf = sqrt(f2);

    // Eqs 5.34–5.36.
    let cn_f = slope * 0.25 * (1.0 + sf) * (1.0 + sf) * alpha_e;
    let cc_f = lb.eta * slope * alpha_e * alpha_e * sf;
    let cm_f = (lb.k0 + lb.k1 * (1.0 - f2) + lb.k2 * sin_cos(AERO_PI * pow_f64(f2, lb.m)).x) * cn_f;

    // Eqs 5.37–5.42.
    let cv = cn_c * (1.0 - 0.25 * (1.0 + sf) * (1.0 + sf));
    let cv_prev = select((*state).cv_prev, cv, first);
    if (*state).tau_v < lb.t_vl {
        (*state).cn_vortex = lag((*state).cn_vortex, cv, cv_prev, ds, lb.t_v);
    } else {
        (*state).cn_vortex = lag((*state).cn_vortex, 0.0, 0.0, ds, lb.t_v);
    }
    (*state).cv_prev = cv;
    let cp_v = 0.2 * (1.0 - sin_cos(AERO_PI * min((*state).tau_v / lb.t_vl, 1.0)).y);
    let cn_total = cn_f + (*state).cn_vortex;
    let cm_total = cm_f - cp_v * (*state).cn_vortex;

    let le_old = (*state).le_separated > 0.5;
    let full_old = (*state).fully_separated > 0.5;
    let lb_loads = abs(alpha_r) <= WINDOW_RAD && !full_old;
    // Eqs 5.43–5.45 use the static drag at the window centre; Model A the curve at α.
    let curve = airfoil_coefficients(airfoil, select(alpha, select(0.0, AERO_PI, reverse), lb_loads), mach);
    var coefficients = curve;
    if lb_loads {
        let sc = sin_cos(alpha_r);
        coefficients = Coefficients(
            cn_total * sc.y + cc_f * sc.x,
            cn_total * sc.x - cc_f * sc.y + curve.cd,
            cm_total + select(0.0, 0.5 * cn_total, reverse),
        );
    }

    // The L-B regime state machine (App. D.2), for the next step.
    var tau = select((*state).tau_v, (*state).tau_v + lb.tau_v_rate * ds, le_old);
    var le = le_old;
    if !le_old && abs(cn_lag) > cn1 {
        le = true;
        tau = 0.0;
    }
    var full = full_old || (le && tau >= lb.t_vl);
    if (le || full) && abs(cn_lag) < cn1 && unloading {
        le = false;
        full = false;
        tau = 0.0;
        (*state).cn_vortex = 0.0;
    }
    (*state).tau_v = tau;
    (*state).le_separated = select(real(0.0), 1.0, le);
    (*state).fully_separated = select(real(0.0), 1.0, full);
    (*state).alpha_prev = alpha;
    return coefficients;
}

// ------------------------------------------------------------------------------------------
// mod.rs

// Model B coefficients (Eqs 5.24–5.26).
fn effective_flow_coefficients(airfoil: u32, alpha: Angle, alpha_eff: real, mach: real) -> Coefficients {
    let e = airfoil_coefficients(airfoil, alpha_eff, mach);
    let sc = sin_cos(alpha.rad - alpha_eff);
    return Coefficients(e.cl * sc.y - e.cd * sc.x, e.cd * sc.y + e.cl * sc.x, e.cm);
}

// `section_loads`: the loads on one section over one step of `dt_s`; `state` is updated.
// `config` and `airfoil` are the offsets of `pack_aero_config` and `pack_airfoil` blocks.
fn section_loads(config: u32, airfoil: u32, geom: SectionGeometry, v_rel_b: Vec3, omega_b: Vec3,
    state: ptr<function, AeroState>, dt_s: real) -> SectionLoads {
    let y34 = Vec3(0.0, geom.three_quarter_chord_m, 0.0);
    let v_app = -(v_rel_b + cross(omega_b, y34));
    let v23 = sqrt(v_app.y * v_app.y + v_app.z * v_app.z);
    if v23 < V_MIN_M_S {
        return SectionLoads(Vec3(0.0), Vec3(0.0), 0.0, 0.0, 0.0, 0.0, 0.0);
    }
    let v_full = sqrt(v_app.x * v_app.x + v_app.y * v_app.y + v_app.z * v_app.z);
    let alpha = Angle(atan2_f64(v_app.z, -v_app.y), v_app.z / v23, -v_app.y / v23);
    let v_flow = select(v_full, v23, aero_flag(config + CONFIG_IN_PLANE));
    let mach = v_flow / geom.speed_of_sound_m_s;
    let rho = geom.air_density_kg_m3 * aero_data[config + CONFIG_DENSITY_FACTOR];
    let c = geom.chord_m;
    let first = (*state).started < 0.5;
    let ds = select((v_flow + (*state).v_flow_prev) * dt_s / c, 0.0, first);

    let kind = u32(aero_data[config + CONFIG_KIND]);
    var coefficients: Coefficients;
    var nc_lift: real = 0.0;
    var nc_moment: real = 0.0;
    if kind == AERO_QUASI_STEADY {
        coefficients = airfoil_coefficients_at(airfoil, alpha, mach);
    } else {
        if first {
            (*state).w_prev = v_flow * alpha.sin;
        }
        let alpha_eff = effective_angle(state, v_flow, alpha.sin, alpha.cos, ds);
        if aero_flag(config + CONFIG_NONCIRCULATORY) {
            let nc = apparent_mass(state, ApparentMassInput(rho, c,
                (geom.quarter_chord_m + geom.three_quarter_chord_m) / c, -v_rel_b.z, v_rel_b.y,
                omega_b.x, dt_s));
            nc_lift = nc.x;
            nc_moment = nc.y;
        }
        if kind == AERO_UNSTEADY {
            coefficients = effective_flow_coefficients(airfoil, alpha, alpha_eff, mach);
        } else {
            let q_lift = 0.5 * rho * v_flow * v_flow;
            coefficients = lb_step(airfoil, load_lb_constants(config),
                LbInput(mach, alpha.rad, alpha_eff, nc_lift / (q_lift * c), ds), state);
        }
    }
    (*state).v_flow_prev = v_flow;
    (*state).started = 1.0;

    // Eqs 5.10–5.11.
    let q_lift = 0.5 * rho * v_flow * v_flow;
    let q_drag = 0.5 * rho * v_full * v_full;
    let lift_dir = Vec3(0.0, alpha.sin, alpha.cos);
    let drag_dir = v_app / v_full;
    var force = q_lift * c * coefficients.cl * lift_dir + q_drag * c * coefficients.cd * drag_dir;
    force.z += nc_lift;
    let y4 = geom.quarter_chord_m;
    let m_c4 = q_lift * c * c * coefficients.cm + nc_moment;
    let moment = Vec3(m_c4 + y4 * force.z, 0.0,
        select(0.0, -y4 * force.x, aero_flag(config + CONFIG_SPANWISE_DRAG_MOMENT)));
    return SectionLoads(force, moment, alpha.rad, mach, dot(force, lift_dir) / (q_lift * c),
        dot(force, drag_dir) / (q_drag * c), m_c4 / (q_lift * c * c));
}
