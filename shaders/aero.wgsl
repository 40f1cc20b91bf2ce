// Twins of src/physics/aero/ (Ch. 5, App. D; docs/aerodynamics.md): the static airfoil curves
// (`airfoil.rs`, user tables of `table.rs`), the Wagner–Jones and apparent-mass updates
// (`unsteady.rs`), Leishman–Beddoes (`dynamic_stall.rs`) and `section_loads` (`mod.rs`).
// Needs linalg.wgsl and math.wgsl before it, and a kernel that declares
// `var<storage, read> aero_data: array<f64>`: airfoils and load-model options are packed there
// by src/batch/gpu/aero.rs (`pack_airfoil`, `pack_aero_config`) and passed as `base` offsets;
// offsets inside a block are relative to its start (docs/gpu-aero.md has the layouts).

// f64::to_degrees / to_radians multiply by these (180/π and π/180 rounded once).
const AERO_DEG: f64 = 57.29577951308232lf;
const AERO_RAD: f64 = 0.017453292519943295lf;
const AERO_PI: f64 = 3.141592653589793lf;
const AERO_TWO_PI: f64 = 6.283185307179586lf;
const V_MIN_M_S: f64 = 1e-3lf;

// Airfoil block: kind, then the fit options or the table's counts, then the table data.

// Load-model block (`AeroConfig`).

// App. D.1: the 64A010 lift slope in 1/deg (4.8701·π/180) and stall angle.
const A_64A010_PER_DEG: f64 = 0.08499927990137583lf;
const ALPHA_L_64A010_DEG: f64 = 10.0lf;
const REVERSE_SLOPE_PER_DEG: f64 = 0.1lf;
const K3: f64 = 0.00066lf;
const K4: f64 = 2.54lf;
// L-B windows' half-width, 20° in rad.
const WINDOW_RAD: f64 = 0.3490658503988659lf;

struct Coefficients {
    cl: f64,
    cd: f64,
    cm: f64,
}

struct Angle {
    rad: f64,
    sin: f64,
    cos: f64,
}

struct MachConstants {
    a: f64,
    alpha_l: f64,
    k1: f64,
    k2: f64,
    alpha_d: f64,
}

struct FitOptions {
    cd0: f64,
    reverse_lift_end_deg: f64,
    literal_cm: bool,
}

struct TableProperties {
    forward_slope_per_rad: f64,
    reverse_slope_per_rad: f64,
    stall_angle_rad: f64,
}

struct SectionGeometry {
    chord_m: f64,
    quarter_chord_m: f64,
    three_quarter_chord_m: f64,
    air_density_kg_m3: f64,
    speed_of_sound_m_s: f64,
}

struct SectionLoads {
    force_per_length_n_m: Vec3,
    moment_per_length_nm_m: Vec3,
    alpha_rad: f64,
    mach: f64,
    cl: f64,
    cd: f64,
    cm: f64,
}

// The Rust `AeroState`, field for field.
struct AeroState {
    started: f64,
    v_flow_prev: f64,
    w_prev: f64,
    x_lag: f64,
    y_lag: f64,
    w0_prev: f64,
    pitch_rate_prev: f64,
    alpha_prev: f64,
    cn_prev: f64,
    d_p: f64,
    f_prev: f64,
    d_f: f64,
    cv_prev: f64,
    cn_vortex: f64,
    tau_v: f64,
    le_separated: f64,
    fully_separated: f64,
}

struct LbConstants {
    t_p: f64,
    s1: f64,
    s2: f64,
    alpha2: f64,
    d_alpha1: f64,
    t_f: f64,
    k0: f64,
    k1: f64,
    k2: f64,
    m: f64,
    t_v: f64,
    eta: f64,
    t_vl: f64,
    tau_v_rate: f64,
    cn1_given: bool,
    cn1: f64,
}

fn aero_flag(at: u32) -> bool {
    return aero_data[at] > 0.5lf;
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
fn mach_constants(mach: f64) -> MachConstants {
    let m = clamp(mach, 0.0lf, 0.95lf);
    return MachConstants(
        0.1lf / sqrt(1.0lf - m * m) - 0.01lf * m,
        15.0lf - 16.0lf * m,
        0.0233lf + 0.342lf * pow_f64(m, 7.15lf),
        2.05lf - 0.95lf * m,
        17.0lf - 23.4lf * m,
    );
}

// `Angle::wrapped_deg`: degrees in [0, 360).
fn wrapped_deg(rad: f64) -> f64 {
    let d = rad * AERO_DEG;
    return d - 360.0lf * floor(d / 360.0lf);
}

fn excess_pow(x: f64, x0: f64, p: f64) -> f64 {
    return pow_f64(max(x - x0, 0.0lf), p);
}

fn flat_plate_lift(alpha: Angle) -> f64 {
    return 2.3lf * alpha.sin * alpha.cos;
}

// Eq. 5.3 rows 161–201; `otherwise` (the flat-plate lift) outside them.
fn reverse_lift(deg: f64, o: FitOptions, otherwise: f64) -> f64 {
    if deg < 161.0lf {
        return otherwise;
    } else if deg < 173.0lf {
        return -0.7lf;
    } else if deg < 187.0lf {
        return REVERSE_SLOPE_PER_DEG * (deg - 180.0lf);
    } else if deg < o.reverse_lift_end_deg {
        return 0.7lf;
    }
    return otherwise;
}

// Eq. 5.3, NACA 0012; the two attached rows share one evaluation (x and its sign).
fn lift_0012(deg: f64, alpha: Angle, mc: MachConstants, o: FitOptions) -> f64 {
    if deg < 20.0lf || deg >= 340.0lf {
        let mirrored = deg >= 340.0lf;
        let x = select(deg, 360.0lf - deg, mirrored);
        let attached = mc.a * x - mc.k1 * excess_pow(x, mc.alpha_l, mc.k2);
        return select(attached, -attached, mirrored);
    }
    return reverse_lift(deg, o, flat_plate_lift(alpha));
}

// App. D.1, NACA 64A010.
fn lift_64a010(deg: f64, alpha: Angle, o: FitOptions) -> f64 {
    if deg <= ALPHA_L_64A010_DEG {
        return A_64A010_PER_DEG * deg;
    } else if deg >= 360.0lf - ALPHA_L_64A010_DEG {
        return -A_64A010_PER_DEG * (360.0lf - deg);
    }
    return reverse_lift(deg, o, flat_plate_lift(alpha));
}

// Eqs 5.4–5.5.
fn drag_prouty(deg: f64, alpha: Angle, mc: MachConstants, o: FitOptions) -> f64 {
    if deg < 20.0lf || deg >= 340.0lf {
        let x = select(deg, 360.0lf - deg, deg >= 340.0lf);
        let x2 = x * x;
        return o.cd0 + (65.8lf * x2 - 0.226lf * x2 * x2 + 0.0046lf * x2 * x2 * x2) * 1e-6lf
            + K3 * excess_pow(x, mc.alpha_d, K4);
    }
    return 1.03lf - 1.02lf * (alpha.cos * alpha.cos - alpha.sin * alpha.sin);
}

fn moment_forward_stall(deg: f64) -> f64 {
    return 4.69e-5lf * deg * deg - 1.17e-2lf * deg + 0.133lf;
}

fn moment_aft_stall(deg: f64) -> f64 {
    return -4.69e-5lf * deg * deg + 2.20e-2lf * deg - 1.98lf;
}

fn moment_reverse(deg: f64) -> f64 {
    return 0.05lf * (deg - 180.0lf);
}

// Eq. 5.6 with the 120–172° and 188–240° rows per `CmReverseFit`.
fn moment_prouty(deg: f64, o: FitOptions) -> f64 {
    if deg < 12.0lf || deg >= 348.0lf {
        return 0.0lf;
    } else if deg < 120.0lf {
        return moment_forward_stall(deg);
    } else if deg < 172.0lf {
        if o.literal_cm {
            let d2 = deg * deg;
            return -4.23e-7lf * d2 * d2 + 2.36e-4lf * d2 * deg - 4.98e-2lf * d2 + 4.52lf * deg
                - 155.46lf;
        }
        let t = (deg - 120.0lf) / 52.0lf;
        let far = moment_forward_stall(120.0lf);
        let rev = moment_reverse(172.0lf);
        return far + (rev - far) * t * t * t;
    } else if deg < 188.0lf {
        return moment_reverse(deg);
    } else if deg < 240.0lf {
        if o.literal_cm {
            let d2 = deg * deg;
            return 2.16e-7lf * d2 * d2 - 1.96e-4lf * d2 * deg + 6.64e-2lf * d2 - 9.96lf * deg
                + 556.78lf;
        }
        let t = (240.0lf - deg) / 52.0lf;
        let far = moment_aft_stall(240.0lf);
        let rev = moment_reverse(188.0lf);
        return far + (rev - far) * t * t * t;
    }
    return moment_aft_stall(deg);
}

// `Airfoil::coefficients_at`.
fn airfoil_coefficients_at(airfoil: u32, alpha: Angle, mach: f64) -> Coefficients {
    let kind = aero_data[airfoil + AIRFOIL_KIND];
    if kind > 1.5lf {
        return table_coefficients(airfoil, alpha.rad, mach);
    }
    let o = FitOptions(aero_data[airfoil + AIRFOIL_CD0],
        aero_data[airfoil + AIRFOIL_REVERSE_LIFT_END_DEG], aero_flag(airfoil + AIRFOIL_CM_REVERSE_FIT));
    let mc = mach_constants(mach);
    let deg = wrapped_deg(alpha.rad);
    var cl: f64;
    if kind < 0.5lf {
        cl = lift_0012(deg, alpha, mc, o);
    } else {
        cl = lift_64a010(deg, alpha, o);
    }
    return Coefficients(cl, drag_prouty(deg, alpha, mc, o), moment_prouty(deg, o));
}

// `Airfoil::coefficients`.
fn airfoil_coefficients(airfoil: u32, alpha_rad: f64, mach: f64) -> Coefficients {
    let sc = sin_cos(alpha_rad);
    return airfoil_coefficients_at(airfoil, Angle(alpha_rad, sc.x, sc.y), mach);
}

// `Airfoil::attached_slope_per_rad`.
fn attached_slope_per_rad(airfoil: u32, mach: f64) -> f64 {
    let kind = aero_data[airfoil + AIRFOIL_KIND];
    if kind > 1.5lf {
        return table_properties(airfoil, mach).forward_slope_per_rad;
    } else if kind > 0.5lf {
        return A_64A010_PER_DEG * AERO_DEG;
    }
    return mach_constants(mach).a * AERO_DEG;
}

// `Airfoil::reverse_slope_per_rad`.
fn reverse_slope_per_rad(airfoil: u32, mach: f64) -> f64 {
    if aero_data[airfoil + AIRFOIL_KIND] > 1.5lf {
        return table_properties(airfoil, mach).reverse_slope_per_rad;
    }
    return REVERSE_SLOPE_PER_DEG * AERO_DEG;
}

// `Airfoil::stall_angle_rad`.
fn stall_angle_rad(airfoil: u32, mach: f64) -> f64 {
    let kind = aero_data[airfoil + AIRFOIL_KIND];
    if kind > 1.5lf {
        return table_properties(airfoil, mach).stall_angle_rad;
    }
    return select(0.2356lf, 0.1745lf, kind > 0.5lf);
}

// ------------------------------------------------------------------------------------------
// table.rs

struct Bracket {
    i: u32,
    t: f64,
}

// `bracket` over the `n` sorted nodes at `nodes`: the interval holding x and the fraction in it
// (the end node with 0 outside); the interval by binary search (`partition_point`).
fn bracket(nodes: u32, n: u32, x: f64) -> Bracket {
    if n < 2u || x <= aero_data[nodes] {
        return Bracket(0u, 0.0lf);
    }
    if x >= aero_data[nodes + n - 1u] {
        return Bracket(n - 1u, 0.0lf);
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
fn rem_euclid_two_pi(x: f64) -> f64 {
    var r = x;
    if abs(x) >= 2.0lf * AERO_TWO_PI {
        r = x - AERO_TWO_PI * trunc(x / AERO_TWO_PI);
    } else if x >= AERO_TWO_PI {
        r = x - AERO_TWO_PI;
    } else if x <= -AERO_TWO_PI {
        r = x + AERO_TWO_PI;
    }
    return select(r, r + AERO_TWO_PI, r < 0.0lf);
}

fn table_alphas(airfoil: u32) -> u32 {
    return u32(aero_data[airfoil + AIRFOIL_TABLE_ALPHAS]);
}

fn table_machs(airfoil: u32) -> u32 {
    return u32(aero_data[airfoil + AIRFOIL_TABLE_MACHS]);
}

// `AirfoilTable::at_row`.
fn table_at_row(airfoil: u32, im: u32, alpha_rad: f64) -> Coefficients {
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
fn table_coefficients(airfoil: u32, alpha_rad: f64, mach: f64) -> Coefficients {
    let machs = airfoil + AIRFOIL_HEADER + table_alphas(airfoil);
    let m = bracket(machs, table_machs(airfoil), mach);
    let lo = table_at_row(airfoil, m.i, alpha_rad);
    if m.t == 0.0lf {
        return lo;
    }
    let hi = table_at_row(airfoil, m.i + 1u, alpha_rad);
    return Coefficients(lo.cl + m.t * (hi.cl - lo.cl), lo.cd + m.t * (hi.cd - lo.cd),
        lo.cm + m.t * (hi.cm - lo.cm));
}

// `AirfoilTable::properties`: the derived constants, linear in Mach.
fn table_properties(airfoil: u32, mach: f64) -> TableProperties {
    let na = table_alphas(airfoil);
    let nm = table_machs(airfoil);
    let machs = airfoil + AIRFOIL_HEADER + na;
    let derived = machs + nm + 3u * na * nm;
    let m = bracket(machs, nm, mach);
    let p = derived + 3u * m.i;
    let lo = TableProperties(aero_data[p], aero_data[p + 1u], aero_data[p + 2u]);
    if m.t == 0.0lf {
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
fn deficiency(previous: f64, amplitude: f64, rate: f64, ds: f64, dw: f64) -> f64 {
    let half = exp_f64(-0.5lf * rate * ds);
    let full = half * half;
    return previous * full + amplitude * dw / 6.0lf * (1.0lf + 4.0lf * half + full);
}

// Eqs 5.21–5.23: advances X, Y and returns α_eff.
fn effective_angle(state: ptr<function, AeroState>, v_flow: f64, sin_alpha: f64, cos_alpha: f64, ds: f64) -> f64 {
    let w = v_flow * sin_alpha;
    let dw = w - (*state).w_prev;
    (*state).x_lag = deficiency((*state).x_lag, 0.165lf, 0.0455lf, ds, dw);
    (*state).y_lag = deficiency((*state).y_lag, 0.335lf, 0.3lf, ds, dw);
    (*state).w_prev = w;
    let w_eff = w - (*state).x_lag - (*state).y_lag;
    return atan2_f64(w_eff, v_flow * cos_alpha);
}

struct ApparentMassInput {
    rho: f64,
    chord_m: f64,
    a_h: f64,
    w0: f64,
    u: f64,
    pitch_rate: f64,
    dt_s: f64,
}

// Eq. 5.27: (normal force, quarter-chord moment) per length.
fn apparent_mass(state: ptr<function, AeroState>, inp: ApparentMassInput) -> vec2<f64> {
    let started = (*state).started > 0.5lf && inp.dt_s > 0.0lf;
    var w0_dot = 0.0lf;
    var theta_ddot = 0.0lf;
    if started {
        w0_dot = (inp.w0 - (*state).w0_prev) / inp.dt_s;
        theta_ddot = (inp.pitch_rate - (*state).pitch_rate_prev) / inp.dt_s;
    }
    (*state).w0_prev = inp.w0;
    (*state).pitch_rate_prev = inp.pitch_rate;
    let b = 0.5lf * inp.chord_m;
    let pi_rho = AERO_PI * inp.rho;
    let lift = pi_rho * b * b * (w0_dot - b * inp.a_h * theta_ddot);
    let moment = -pi_rho * b * b * b
        * (0.5lf * w0_dot + 0.5lf * inp.u * inp.pitch_rate + b * (0.125lf - 0.5lf * inp.a_h) * theta_ddot);
    return vec2<f64>(lift, moment);
}

// ------------------------------------------------------------------------------------------
// dynamic_stall.rs

// Eqs 5.30–5.31.
fn separation_point(abs_alpha: f64, alpha1: f64, lb: LbConstants) -> f64 {
    if abs_alpha <= alpha1 {
        return 1.0lf - 0.3lf * exp_f64((abs_alpha - alpha1) / lb.s1);
    }
    return 0.04lf + 0.66lf * exp_f64((alpha1 - abs_alpha) / lb.s2);
}

// Eqs 5.28 and 5.32.
fn lag(d: f64, x: f64, x_prev: f64, ds: f64, t: f64) -> f64 {
    let half = exp_f64(-0.5lf * ds / t);
    return d * half * half + (x - x_prev) * half;
}

fn wrap_pi(a: f64) -> f64 {
    return a - AERO_TWO_PI * ceil((a + AERO_PI) / AERO_TWO_PI) + AERO_TWO_PI;
}

// The mirrored section's angle in reverse flow (`to_reduced`).
fn reduced_angle(a: f64, reverse: bool) -> f64 {
    return select(a, wrap_pi(a - AERO_PI), reverse);
}

struct LbInput {
    mach: f64,
    alpha: f64,
    alpha_eff: f64,
    cn_nc: f64,
    ds: f64,
}

// `dynamic_stall::step`. Each airfoil curve is read once per branch taken in Rust: the
// critical-C_N probe (α1 forward, 180° + α2 reverse) and the final curve (the window centre's
// drag or Model A) are one call each at the angle Rust would read.
fn lb_step(airfoil: u32, lb: LbConstants, input: LbInput, state: ptr<function, AeroState>) -> Coefficients {
    let mach = input.mach;
    let alpha = input.alpha;
    let ds = input.ds;
    let first = (*state).started < 0.5lf;
    let reverse = abs(alpha) > 0.5lf * AERO_PI;
    let alpha_r = reduced_angle(alpha, reverse);
    let alpha_e = reduced_angle(input.alpha_eff, reverse);
    let alpha_r_prev = select(reduced_angle((*state).alpha_prev, reverse), alpha_r, first);
    var slope: f64;
    var alpha1: f64;
    var probe: f64;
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
    let d_alpha1 = select(0.0lf, lb.d_alpha1 * sqrt(sqrt(max(1.0lf - f_now, 0.0lf))), unloading);
    let f_prime = separation_point(abs(cn_lag / slope), alpha1 - d_alpha1, lb);
    let f_prev = select((*state).f_prev, f_prime, first);
    (*state).d_f = lag((*state).d_f, f_prime, f_prev, ds, lb.t_f);
    (*state).f_prev = f_prime;
    let f2 = clamp(f_prime - (*state).d_f, 0.0lf, 1.0lf);
    let sf = sqrt(f2);

    // Eqs 5.34–5.36.
    let cn_f = slope * 0.25lf * (1.0lf + sf) * (1.0lf + sf) * alpha_e;
    let cc_f = lb.eta * slope * alpha_e * alpha_e * sf;
    let cm_f = (lb.k0 + lb.k1 * (1.0lf - f2) + lb.k2 * sin_cos(AERO_PI * pow_f64(f2, lb.m)).x) * cn_f;

    // Eqs 5.37–5.42.
    let cv = cn_c * (1.0lf - 0.25lf * (1.0lf + sf) * (1.0lf + sf));
    let cv_prev = select((*state).cv_prev, cv, first);
    if (*state).tau_v < lb.t_vl {
        (*state).cn_vortex = lag((*state).cn_vortex, cv, cv_prev, ds, lb.t_v);
    } else {
        (*state).cn_vortex = lag((*state).cn_vortex, 0.0lf, 0.0lf, ds, lb.t_v);
    }
    (*state).cv_prev = cv;
    let cp_v = 0.2lf * (1.0lf - sin_cos(AERO_PI * min((*state).tau_v / lb.t_vl, 1.0lf)).y);
    let cn_total = cn_f + (*state).cn_vortex;
    let cm_total = cm_f - cp_v * (*state).cn_vortex;

    let le_old = (*state).le_separated > 0.5lf;
    let full_old = (*state).fully_separated > 0.5lf;
    let lb_loads = abs(alpha_r) <= WINDOW_RAD && !full_old;
    // Eqs 5.43–5.45 use the static drag at the window centre; Model A the curve at α.
    let curve = airfoil_coefficients(airfoil, select(alpha, select(0.0lf, AERO_PI, reverse), lb_loads), mach);
    var coefficients = curve;
    if lb_loads {
        let sc = sin_cos(alpha_r);
        coefficients = Coefficients(
            cn_total * sc.y + cc_f * sc.x,
            cn_total * sc.x - cc_f * sc.y + curve.cd,
            cm_total + select(0.0lf, 0.5lf * cn_total, reverse),
        );
    }

    // The L-B regime state machine (App. D.2), for the next step.
    var tau = select((*state).tau_v, (*state).tau_v + lb.tau_v_rate * ds, le_old);
    var le = le_old;
    if !le_old && abs(cn_lag) > cn1 {
        le = true;
        tau = 0.0lf;
    }
    var full = full_old || (le && tau >= lb.t_vl);
    if (le || full) && abs(cn_lag) < cn1 && unloading {
        le = false;
        full = false;
        tau = 0.0lf;
        (*state).cn_vortex = 0.0lf;
    }
    (*state).tau_v = tau;
    (*state).le_separated = select(0.0lf, 1.0lf, le);
    (*state).fully_separated = select(0.0lf, 1.0lf, full);
    (*state).alpha_prev = alpha;
    return coefficients;
}

// ------------------------------------------------------------------------------------------
// mod.rs

// Model B coefficients (Eqs 5.24–5.26).
fn effective_flow_coefficients(airfoil: u32, alpha: Angle, alpha_eff: f64, mach: f64) -> Coefficients {
    let e = airfoil_coefficients(airfoil, alpha_eff, mach);
    let sc = sin_cos(alpha.rad - alpha_eff);
    return Coefficients(e.cl * sc.y - e.cd * sc.x, e.cd * sc.y + e.cl * sc.x, e.cm);
}

// `section_loads`: the loads on one section over one step of `dt_s`; `state` is updated.
// `config` and `airfoil` are the offsets of `pack_aero_config` and `pack_airfoil` blocks.
fn section_loads(config: u32, airfoil: u32, geom: SectionGeometry, v_rel_b: Vec3, omega_b: Vec3,
    state: ptr<function, AeroState>, dt_s: f64) -> SectionLoads {
    let y34 = Vec3(0.0lf, geom.three_quarter_chord_m, 0.0lf);
    let v_app = -(v_rel_b + cross(omega_b, y34));
    let v23 = sqrt(v_app.y * v_app.y + v_app.z * v_app.z);
    if v23 < V_MIN_M_S {
        return SectionLoads(Vec3(0.0lf), Vec3(0.0lf), 0.0lf, 0.0lf, 0.0lf, 0.0lf, 0.0lf);
    }
    let v_full = sqrt(v_app.x * v_app.x + v_app.y * v_app.y + v_app.z * v_app.z);
    let alpha = Angle(atan2_f64(v_app.z, -v_app.y), v_app.z / v23, -v_app.y / v23);
    let v_flow = select(v_full, v23, aero_flag(config + CONFIG_IN_PLANE));
    let mach = v_flow / geom.speed_of_sound_m_s;
    let rho = geom.air_density_kg_m3 * aero_data[config + CONFIG_DENSITY_FACTOR];
    let c = geom.chord_m;
    let first = (*state).started < 0.5lf;
    let ds = select((v_flow + (*state).v_flow_prev) * dt_s / c, 0.0lf, first);

    let kind = aero_data[config + CONFIG_KIND];
    var coefficients: Coefficients;
    var nc_lift = 0.0lf;
    var nc_moment = 0.0lf;
    if kind < 0.5lf {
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
        if kind < 1.5lf {
            coefficients = effective_flow_coefficients(airfoil, alpha, alpha_eff, mach);
        } else {
            let q_lift = 0.5lf * rho * v_flow * v_flow;
            coefficients = lb_step(airfoil, load_lb_constants(config),
                LbInput(mach, alpha.rad, alpha_eff, nc_lift / (q_lift * c), ds), state);
        }
    }
    (*state).v_flow_prev = v_flow;
    (*state).started = 1.0lf;

    // Eqs 5.10–5.11.
    let q_lift = 0.5lf * rho * v_flow * v_flow;
    let q_drag = 0.5lf * rho * v_full * v_full;
    let lift_dir = Vec3(0.0lf, alpha.sin, alpha.cos);
    let drag_dir = v_app / v_full;
    var force = q_lift * c * coefficients.cl * lift_dir + q_drag * c * coefficients.cd * drag_dir;
    force.z += nc_lift;
    let y4 = geom.quarter_chord_m;
    let m_c4 = q_lift * c * c * coefficients.cm + nc_moment;
    let moment = Vec3(m_c4 + y4 * force.z, 0.0lf,
        select(0.0lf, -y4 * force.x, aero_flag(config + CONFIG_SPANWISE_DRAG_MOMENT)));
    return SectionLoads(force, moment, alpha.rad, mach, dot(force, lift_dir) / (q_lift * c),
        dot(force, drag_dir) / (q_drag * c), m_c4 / (q_lift * c * c));
}
