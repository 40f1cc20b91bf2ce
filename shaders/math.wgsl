// f64 elementary functions from + − × ÷, `floor`, `abs`, `select` and comparisons: lavapipe's
// f64 `sin`, `cos`, `exp`, `log`, `pow`, `atan2` return wrong values without an error
// (docs/gpu.md). Twins of Rust's `f64` methods of the same names (less the `_f64`), tested against
// them over wide ranges in tests/gpu_aero_twins.rs (docs/gpu-aero.md gives the agreement).
// Series are written out: counted loops inside big kernels were once miscompiled by lavapipe.

// `sin_cos`: Cody–Waite reduction by π/2 and Taylor series to the 21st/20th power on |r| ≤ π/4;
// agrees with Rust's `f64::sin_cos` to a few ulp for |x| ≲ 1e5.

// (sin x, cos x) from + − × and floor.
fn sin_cos(x: f64) -> vec2<f64> {
    // π/2 in three parts (Cody–Waite, fdlibm's pio2_1, pio2_2, pio2_2t): the first two products
    // are exact for |k| < 2^20.
    let k = floor(x * 0.63661977236758134308lf + 0.5lf);
    let r = ((x - k * 1.57079632673412561417lf) - k * 6.07710050630396597660e-11lf)
        - k * 2.02226624879595063154e-21lf;
    let r2 = r * r;
    // Horner: sin r = r(1 − r²/3!(1 − r²/(4·5)(1 − …))), cos r = 1 − r²/2(1 − r²/(3·4)(…)), to
    // r²¹ and r²⁰. Written out: inside the rotor kernel Mesa (lavapipe) ran a counted loop here
    // once (sin r ≈ r(1 − r²/420)), which the twin kernel did not show.
    var s = 1.0lf - r2 / 420.0lf;
    var c = 1.0lf - r2 / 380.0lf;
    s = 1.0lf - s * r2 / 342.0lf;
    c = 1.0lf - c * r2 / 306.0lf;
    s = 1.0lf - s * r2 / 272.0lf;
    c = 1.0lf - c * r2 / 240.0lf;
    s = 1.0lf - s * r2 / 210.0lf;
    c = 1.0lf - c * r2 / 182.0lf;
    s = 1.0lf - s * r2 / 156.0lf;
    c = 1.0lf - c * r2 / 132.0lf;
    s = 1.0lf - s * r2 / 110.0lf;
    c = 1.0lf - c * r2 / 90.0lf;
    s = 1.0lf - s * r2 / 72.0lf;
    c = 1.0lf - c * r2 / 56.0lf;
    s = 1.0lf - s * r2 / 42.0lf;
    c = 1.0lf - c * r2 / 30.0lf;
    s = 1.0lf - s * r2 / 20.0lf;
    c = 1.0lf - c * r2 / 12.0lf;
    s = 1.0lf - s * r2 / 6.0lf;
    c = 1.0lf - c * r2 / 2.0lf;
    s = s * r;
    let q = u32(i32(k - 4.0lf * floor(k * 0.25lf)));
    switch q {
        case 0u: { return vec2<f64>(s, c); }
        case 1u: { return vec2<f64>(c, -s); }
        case 2u: { return vec2<f64>(-s, -c); }
        default: { return vec2<f64>(-c, s); }
    }
}

// 2^k for an integer-valued k in [−1022, 1023], exactly: the product of the powers of two of k's
// bits (each a literal power of two, so every product is exact).
fn pow2_int(k: f64) -> f64 {
    let a = u32(abs(k));
    var p = 1.0lf;
    p = p * select(1.0lf, 2.0lf, (a & 1u) != 0u);
    p = p * select(1.0lf, 4.0lf, (a & 2u) != 0u);
    p = p * select(1.0lf, 16.0lf, (a & 4u) != 0u);
    p = p * select(1.0lf, 256.0lf, (a & 8u) != 0u);
    p = p * select(1.0lf, 65536.0lf, (a & 16u) != 0u);
    p = p * select(1.0lf, 4294967296.0lf, (a & 32u) != 0u);
    p = p * select(1.0lf, 1.8446744073709552e19lf, (a & 64u) != 0u);
    p = p * select(1.0lf, 3.402823669209385e38lf, (a & 128u) != 0u);
    p = p * select(1.0lf, 1.157920892373162e77lf, (a & 256u) != 0u);
    p = p * select(1.0lf, 1.3407807929942597e154lf, (a & 512u) != 0u);
    return select(p, 1.0lf / p, k < 0.0lf);
}

// e^x (fdlibm's e_exp.c): x = k ln 2 + r with |r| ≤ ln2/2 (ln 2 in two parts, k·ln2_hi exact),
// e^r by its Remez rational form, then scaled by 2^k in two steps (the second rounds once, also
// into subnormals). 0 below −745.13, +∞ (an overflowing product) above 709.78.
fn exp_f64(x: f64) -> f64 {
    let k = floor(x * 1.44269504088896338700e+00lf + 0.5lf);
    let hi = x - k * 6.93147180369123816490e-01lf;
    let lo = k * 1.90821492927058770002e-10lf;
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (1.66666666666666019037e-01lf + t * (-2.77777777770155933842e-03lf
        + t * (6.61375632143793436117e-05lf + t * (-1.65339022054652515390e-06lf
        + t * 4.13813679705723846039e-08lf))));
    let y = 1.0lf - ((lo - (r * c) / (2.0lf - c)) - hi);
    // 2^k as 2^(k − h)·2^h, both factors normal for k ∈ [−1074, 1023].
    let h = floor(k * 0.5lf);
    let e = y * pow2_int(k - h) * pow2_int(h);
    return select(select(e, 0.0lf, x < -745.1332191019412lf), x * 1.0e308lf, x > 709.782712893384lf);
}

// ln x for x > 0 (fdlibm's e_log.c): x = 2^k (1 + f) with √2/2 ≤ 1 + f < √2 (k found by
// halving and doubling by exact powers of two), ln(1 + f) = 2s + s·R(s²) with s = f/(2 + f).
// Not for x ≤ 0, ∞ or subnormal x (the callers only pass positive normal numbers).
fn log_f64(x: f64) -> f64 {
    var m = x;
    var k = 0.0lf;
    // Bring m into [1, 2) by steps of 2^512 … 2^1: down by 2^s while m ≥ 2^s, up by 2^s while
    // m < 2^(1−s).
    var up = m >= 1.3407807929942597e154lf;
    m = select(m, m * 7.458340731200207e-155lf, up);
    k = k + select(0.0lf, 512.0lf, up);
    up = m >= 1.157920892373162e77lf;
    m = select(m, m * 8.636168555094445e-78lf, up);
    k = k + select(0.0lf, 256.0lf, up);
    up = m >= 3.402823669209385e38lf;
    m = select(m, m * 2.938735877055719e-39lf, up);
    k = k + select(0.0lf, 128.0lf, up);
    up = m >= 1.8446744073709552e19lf;
    m = select(m, m * 5.421010862427522e-20lf, up);
    k = k + select(0.0lf, 64.0lf, up);
    up = m >= 4294967296.0lf;
    m = select(m, m * 2.3283064365386963e-10lf, up);
    k = k + select(0.0lf, 32.0lf, up);
    up = m >= 65536.0lf;
    m = select(m, m * 1.52587890625e-05lf, up);
    k = k + select(0.0lf, 16.0lf, up);
    up = m >= 256.0lf;
    m = select(m, m * 0.00390625lf, up);
    k = k + select(0.0lf, 8.0lf, up);
    up = m >= 16.0lf;
    m = select(m, m * 0.0625lf, up);
    k = k + select(0.0lf, 4.0lf, up);
    up = m >= 4.0lf;
    m = select(m, m * 0.25lf, up);
    k = k + select(0.0lf, 2.0lf, up);
    up = m >= 2.0lf;
    m = select(m, m * 0.5lf, up);
    k = k + select(0.0lf, 1.0lf, up);
    var down = m < 1.4916681462400413e-154lf;
    m = select(m, m * 1.3407807929942597e154lf, down);
    k = k - select(0.0lf, 512.0lf, down);
    down = m < 1.727233711018889e-77lf;
    m = select(m, m * 1.157920892373162e77lf, down);
    k = k - select(0.0lf, 256.0lf, down);
    down = m < 5.877471754111438e-39lf;
    m = select(m, m * 3.402823669209385e38lf, down);
    k = k - select(0.0lf, 128.0lf, down);
    down = m < 1.0842021724855044e-19lf;
    m = select(m, m * 1.8446744073709552e19lf, down);
    k = k - select(0.0lf, 64.0lf, down);
    down = m < 4.656612873077393e-10lf;
    m = select(m, m * 4294967296.0lf, down);
    k = k - select(0.0lf, 32.0lf, down);
    down = m < 3.0517578125e-05lf;
    m = select(m, m * 65536.0lf, down);
    k = k - select(0.0lf, 16.0lf, down);
    down = m < 0.0078125lf;
    m = select(m, m * 256.0lf, down);
    k = k - select(0.0lf, 8.0lf, down);
    down = m < 0.125lf;
    m = select(m, m * 16.0lf, down);
    k = k - select(0.0lf, 4.0lf, down);
    down = m < 0.5lf;
    m = select(m, m * 4.0lf, down);
    k = k - select(0.0lf, 2.0lf, down);
    down = m < 1.0lf;
    m = select(m, m * 2.0lf, down);
    k = k - select(0.0lf, 1.0lf, down);
    // m ∈ [1, 2) → [√2/2, √2).
    let big = m > 1.4142135623730951lf;
    m = select(m, m * 0.5lf, big);
    k = k + select(0.0lf, 1.0lf, big);
    let f = m - 1.0lf;
    let s = f / (2.0lf + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (3.999999999940941908e-01lf + w * (2.222219843214978396e-01lf
        + w * 1.531383769920937332e-01lf));
    let t2 = z * (6.666666666666735130e-01lf + w * (2.857142874366239149e-01lf
        + w * (1.818357216161805012e-01lf + w * 1.479819860511658591e-01lf)));
    let r = t2 + t1;
    let hfsq = 0.5lf * f * f;
    return k * 6.93147180369123816490e-01lf
        - ((hfsq - (s * (hfsq + r) + k * 1.90821492927058770002e-10lf)) - f);
}

// x^y for x ≥ 0 (`f64::powf` on the callers' ranges): e^(y ln x), with 0^y = 0 for y > 0 and
// x^0 = 1. The relative error grows as |y ln x|·ε (about 1e-15 at |y ln x| = 10).
fn pow_f64(x: f64, y: f64) -> f64 {
    let p = exp_f64(y * log_f64(select(x, 1.0lf, x <= 0.0lf)));
    return select(select(p, 0.0lf, x <= 0.0lf), 1.0lf, y == 0.0lf);
}

// atan x (fdlibm's s_atan.c): |x| reduced to |t| < 7/16 about 0.5, 1, 1.5 or ∞, and
// atan t = t − t·(odd series to t²³) split in two halves.
fn atan_f64(x: f64) -> f64 {
    let ax = abs(x);
    var t = ax;
    var hi = 0.0lf;
    var lo = 0.0lf;
    let reduced = ax >= 0.4375lf;
    if ax >= 2.4375lf {
        t = -1.0lf / ax;
        hi = 1.57079632679489655800e+00lf;
        lo = 6.12323399573676603587e-17lf;
    } else if ax >= 1.1875lf {
        t = (ax - 1.5lf) / (1.0lf + 1.5lf * ax);
        hi = 9.82793723247329054082e-01lf;
        lo = 1.39033110312309984516e-17lf;
    } else if ax >= 0.6875lf {
        t = (ax - 1.0lf) / (ax + 1.0lf);
        hi = 7.85398163397448278999e-01lf;
        lo = 3.06161699786838301793e-17lf;
    } else if reduced {
        t = (2.0lf * ax - 1.0lf) / (2.0lf + ax);
        hi = 4.63647609000806093515e-01lf;
        lo = 2.26987774529616870924e-17lf;
    }
    let z = t * t;
    let w = z * z;
    let s1 = z * (3.33333333333329318027e-01lf + w * (1.42857142725034663711e-01lf
        + w * (9.09088713343650656196e-02lf + w * (6.66107313738753120669e-02lf
        + w * (4.97687799461593236017e-02lf + w * 1.62858201153657823623e-02lf)))));
    let s2 = w * (-1.99999999998764832476e-01lf + w * (-1.11111104054623557880e-01lf
        + w * (-7.69187620504482999495e-02lf + w * (-5.83357013379057348645e-02lf
        + w * -3.65315727442169155270e-02lf))));
    var a = t - t * (s1 + s2);
    if reduced {
        a = hi - ((t * (s1 + s2) - lo) - t);
    }
    return select(a, -a, x < 0.0lf);
}

// atan2(y, x) in [−π, π] (fdlibm's e_atan2.c): atan |y/x| moved to the quadrant of (x, y) with
// π's low part. (0, x < 0) gives +π whatever the sign of the zero; (0, 0) gives 0.
fn atan2_f64(y: f64, x: f64) -> f64 {
    let pi = 3.1415926535897931160e+00lf;
    let pi_lo = 1.2246467991473531772e-16lf;
    if y == 0.0lf {
        return select(y, pi, x < 0.0lf);
    }
    if x == 0.0lf {
        return select(0.5lf * pi, -0.5lf * pi, y < 0.0lf);
    }
    let q = abs(y / x);
    var z = atan_f64(q);
    // fdlibm: |y/x| beyond 2^60 is π/2, below 2^−60 with x < 0 it is 0 before the turn.
    z = select(z, 0.5lf * pi + 0.5lf * pi_lo, q > 1.152921504606847e18lf);
    z = select(z, 0.0lf, x < 0.0lf && q < 8.673617379884035e-19lf);
    if x > 0.0lf {
        return select(z, -z, y < 0.0lf);
    }
    let turned = pi - (z - pi_lo);
    return select(turned, -turned, y < 0.0lf);
}
