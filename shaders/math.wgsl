// f64 elementary functions from + − × ÷, `floor`, `abs`, `select` and comparisons: lavapipe's
// f64 `sin`, `cos`, `exp`, `log`, `pow`, `atan2` return wrong values without an error
// (docs/gpu.md). Twins of Rust's `f64` methods of the same names (less the `_f64`), tested against
// them over wide ranges in tests/gpu/gpu_aero_twins.rs (docs/gpu-aero.md gives the agreement).
// Series are written out: counted loops inside big kernels were once miscompiled by lavapipe.

// `sin_cos`: Cody–Waite reduction by π/2 and Taylor series to the 21st/20th power on |r| ≤ π/4;
// agrees with Rust's `f64::sin_cos` to a few ulp for |x| ≲ 1e5.

// (sin x, cos x) from + − × and floor.
fn sin_cos(x: real) -> vec2<real> {
    // π/2 in three parts (Cody–Waite, fdlibm's pio2_1, pio2_2, pio2_2t): the first two products
    // are exact for |k| < 2^20.
    let k = floor(x * 0.63661977236758134308 + 0.5);
    let r = ((x - k * 1.57079632673412561417) - k * 6.07710050630396597660e-11)
        - k * 2.02226624879595063154e-21;
    let r2 = r * r;
    // Horner: sin r = r(1 − r²/3!(1 − r²/(4·5)(1 − …))), cos r = 1 − r²/2(1 − r²/(3·4)(…)), to
    // r²¹ and r²⁰. Written out: inside the rotor kernel Mesa (lavapipe) ran a counted loop here
    // once (sin r ≈ r(1 − r²/420)), which the twin kernel did not show.
    var s = 1.0 - r2 / 420.0;
    var c = 1.0 - r2 / 380.0;
    s = 1.0 - s * r2 / 342.0;
    c = 1.0 - c * r2 / 306.0;
    s = 1.0 - s * r2 / 272.0;
    c = 1.0 - c * r2 / 240.0;
    s = 1.0 - s * r2 / 210.0;
    c = 1.0 - c * r2 / 182.0;
    s = 1.0 - s * r2 / 156.0;
    c = 1.0 - c * r2 / 132.0;
    s = 1.0 - s * r2 / 110.0;
    c = 1.0 - c * r2 / 90.0;
    s = 1.0 - s * r2 / 72.0;
    c = 1.0 - c * r2 / 56.0;
    s = 1.0 - s * r2 / 42.0;
    c = 1.0 - c * r2 / 30.0;
    s = 1.0 - s * r2 / 20.0;
    c = 1.0 - c * r2 / 12.0;
    s = 1.0 - s * r2 / 6.0;
    c = 1.0 - c * r2 / 2.0;
    s = s * r;
    let q = u32(i32(k - 4.0 * floor(k * 0.25)));
    switch q {
        case 0u: { return vec2<real>(s, c); }
        case 1u: { return vec2<real>(c, -s); }
        case 2u: { return vec2<real>(-s, -c); }
        default: { return vec2<real>(-c, s); }
    }
}

// 2^k for an integer-valued k in [−1022, 1023], exactly: the product of the powers of two of k's
// bits (each a literal power of two, so every product is exact).
fn pow2_int(k: real) -> real {
    let a = u32(abs(k));
    var p: real = 1.0;
    p = p * select(real(1.0), 2.0, (a & 1u) != 0u);
    p = p * select(real(1.0), 4.0, (a & 2u) != 0u);
    p = p * select(real(1.0), 16.0, (a & 4u) != 0u);
    p = p * select(real(1.0), 256.0, (a & 8u) != 0u);
    p = p * select(real(1.0), 65536.0, (a & 16u) != 0u);
    p = p * select(real(1.0), 4294967296.0, (a & 32u) != 0u);
    p = p * select(real(1.0), 1.8446744073709552e19, (a & 64u) != 0u);
    p = p * select(real(1.0), 3.402823669209385e38, (a & 128u) != 0u);
    p = p * select(real(1.0), 1.157920892373162e77, (a & 256u) != 0u);
    p = p * select(real(1.0), 1.3407807929942597e154, (a & 512u) != 0u);
    return select(p, 1.0 / p, k < 0.0);
}

// e^x (fdlibm's e_exp.c): x = k ln 2 + r with |r| ≤ ln2/2 (ln 2 in two parts, k·ln2_hi exact),
// e^r by its Remez rational form, then scaled by 2^k in two steps (the second rounds once, also
// into subnormals). 0 below −745.13, +∞ (an overflowing product) above 709.78.
fn exp_f64(x: real) -> real {
    let k = floor(x * 1.44269504088896338700e+00 + 0.5);
    let hi = x - k * 6.93147180369123816490e-01;
    let lo = k * 1.90821492927058770002e-10;
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (1.66666666666666019037e-01 + t * (-2.77777777770155933842e-03
        + t * (6.61375632143793436117e-05 + t * (-1.65339022054652515390e-06
        + t * 4.13813679705723846039e-08))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // 2^k as 2^(k − h)·2^h, both factors normal for k ∈ [−1074, 1023].
    let h = floor(k * 0.5);
    let e = y * pow2_int(k - h) * pow2_int(h);
    return select(select(e, 0.0, x < -745.1332191019412), x * 1.0e308, x > 709.782712893384);
}

// ln x for x > 0 (fdlibm's e_log.c): x = 2^k (1 + f) with √2/2 ≤ 1 + f < √2 (k found by
// halving and doubling by exact powers of two), ln(1 + f) = 2s + s·R(s²) with s = f/(2 + f).
// Not for x ≤ 0, ∞ or subnormal x (the callers only pass positive normal numbers).
fn log_f64(x: real) -> real {
    var m = x;
    var k: real = 0.0;
    // Bring m into [1, 2) by steps of 2^512 … 2^1: down by 2^s while m ≥ 2^s, up by 2^s while
    // m < 2^(1−s).
    var up = m >= 1.3407807929942597e154;
    m = select(m, m * 7.458340731200207e-155, up);
    k = k + select(real(0.0), 512.0, up);
    up = m >= 1.157920892373162e77;
    m = select(m, m * 8.636168555094445e-78, up);
    k = k + select(real(0.0), 256.0, up);
    up = m >= 3.402823669209385e38;
    m = select(m, m * 2.938735877055719e-39, up);
    k = k + select(real(0.0), 128.0, up);
    up = m >= 1.8446744073709552e19;
    m = select(m, m * 5.421010862427522e-20, up);
    k = k + select(real(0.0), 64.0, up);
    up = m >= 4294967296.0;
    m = select(m, m * 2.3283064365386963e-10, up);
    k = k + select(real(0.0), 32.0, up);
    up = m >= 65536.0;
    m = select(m, m * 1.52587890625e-05, up);
    k = k + select(real(0.0), 16.0, up);
    up = m >= 256.0;
    m = select(m, m * 0.00390625, up);
    k = k + select(real(0.0), 8.0, up);
    up = m >= 16.0;
    m = select(m, m * 0.0625, up);
    k = k + select(real(0.0), 4.0, up);
    up = m >= 4.0;
    m = select(m, m * 0.25, up);
    k = k + select(real(0.0), 2.0, up);
    up = m >= 2.0;
    m = select(m, m * 0.5, up);
    k = k + select(real(0.0), 1.0, up);
    var down = m < 1.4916681462400413e-154;
    m = select(m, m * 1.3407807929942597e154, down);
    k = k - select(real(0.0), 512.0, down);
    down = m < 1.727233711018889e-77;
    m = select(m, m * 1.157920892373162e77, down);
    k = k - select(real(0.0), 256.0, down);
    down = m < 5.877471754111438e-39;
    m = select(m, m * 3.402823669209385e38, down);
    k = k - select(real(0.0), 128.0, down);
    down = m < 1.0842021724855044e-19;
    m = select(m, m * 1.8446744073709552e19, down);
    k = k - select(real(0.0), 64.0, down);
    down = m < 4.656612873077393e-10;
    m = select(m, m * 4294967296.0, down);
    k = k - select(real(0.0), 32.0, down);
    down = m < 3.0517578125e-05;
    m = select(m, m * 65536.0, down);
    k = k - select(real(0.0), 16.0, down);
    down = m < 0.0078125;
    m = select(m, m * 256.0, down);
    k = k - select(real(0.0), 8.0, down);
    down = m < 0.125;
    m = select(m, m * 16.0, down);
    k = k - select(real(0.0), 4.0, down);
    down = m < 0.5;
    m = select(m, m * 4.0, down);
    k = k - select(real(0.0), 2.0, down);
    down = m < 1.0;
    m = select(m, m * 2.0, down);
    k = k - select(real(0.0), 1.0, down);
    // m ∈ [1, 2) → [√2/2, √2).
    let big = m > 1.4142135623730951;
    m = select(m, m * 0.5, big);
    k = k + select(real(0.0), 1.0, big);
    let f = m - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (3.999999999940941908e-01 + w * (2.222219843214978396e-01
        + w * 1.531383769920937332e-01));
    let t2 = z * (6.666666666666735130e-01 + w * (2.857142874366239149e-01
        + w * (1.818357216161805012e-01 + w * 1.479819860511658591e-01)));
    let r = t2 + t1;
    let hfsq = 0.5 * f * f;
    return k * 6.93147180369123816490e-01
        - ((hfsq - (s * (hfsq + r) + k * 1.90821492927058770002e-10)) - f);
}

// x^y for x ≥ 0 (`f64::powf` on the callers' ranges): e^(y ln x), with 0^y = 0 for y > 0 and
// x^0 = 1. The relative error grows as |y ln x|·ε (about 1e-15 at |y ln x| = 10).
fn pow_f64(x: real, y: real) -> real {
    let p = exp_f64(y * log_f64(select(x, 1.0, x <= 0.0)));
    return select(select(p, 0.0, x <= 0.0), 1.0, y == 0.0);
}

// atan x (fdlibm's s_atan.c): |x| reduced to |t| < 7/16 about 0.5, 1, 1.5 or ∞, and
// atan t = t − t·(odd series to t²³) split in two halves.
fn atan_f64(x: real) -> real {
    let ax = abs(x);
    var t = ax;
    var hi: real = 0.0;
    var lo: real = 0.0;
    let reduced = ax >= 0.4375;
    if ax >= 2.4375 {
        t = -1.0 / ax;
        hi = 1.57079632679489655800e+00;
        lo = 6.12323399573676603587e-17;
    } else if ax >= 1.1875 {
        t = (ax - 1.5) / (1.0 + 1.5 * ax);
        hi = 9.82793723247329054082e-01;
        lo = 1.39033110312309984516e-17;
    } else if ax >= 0.6875 {
        t = (ax - 1.0) / (ax + 1.0);
        hi = 7.85398163397448278999e-01;
        lo = 3.06161699786838301793e-17;
    } else if reduced {
        t = (2.0 * ax - 1.0) / (2.0 + ax);
        hi = 4.63647609000806093515e-01;
        lo = 2.26987774529616870924e-17;
    }
    let z = t * t;
    let w = z * z;
    let s1 = z * (3.33333333333329318027e-01 + w * (1.42857142725034663711e-01
        + w * (9.09088713343650656196e-02 + w * (6.66107313738753120669e-02
        + w * (4.97687799461593236017e-02 + w * 1.62858201153657823623e-02)))));
    let s2 = w * (-1.99999999998764832476e-01 + w * (-1.11111104054623557880e-01
        + w * (-7.69187620504482999495e-02 + w * (-5.83357013379057348645e-02
        + w * -3.65315727442169155270e-02))));
    var a = t - t * (s1 + s2);
    if reduced {
        a = hi - ((t * (s1 + s2) - lo) - t);
    }
    return select(a, -a, x < 0.0);
}

// atan2(y, x) in [−π, π] (fdlibm's e_atan2.c): atan |y/x| moved to the quadrant of (x, y) with
// π's low part. (0, x < 0) gives +π whatever the sign of the zero; (0, 0) gives 0.
fn atan2_f64(y: real, x: real) -> real {
    let pi: real = 3.1415926535897931160e+00;
    let pi_lo: real = 1.2246467991473531772e-16;
    if y == 0.0 {
        return select(y, pi, x < 0.0);
    }
    if x == 0.0 {
        return select(0.5 * pi, -0.5 * pi, y < 0.0);
    }
    let q = abs(y / x);
    var z = atan_f64(q);
    // fdlibm: |y/x| beyond 2^60 is π/2, below 2^−60 with x < 0 it is 0 before the turn.
    z = select(z, 0.5 * pi + 0.5 * pi_lo, q > 1.152921504606847e18);
    z = select(z, 0.0, x < 0.0 && q < 8.673617379884035e-19);
    if x > 0.0 {
        return select(z, -z, y < 0.0);
    }
    let turned = pi - (z - pi_lo);
    return select(turned, -turned, y < 0.0);
}
