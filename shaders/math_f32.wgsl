// math.wgsl's functions for f32 kernels: the WGSL built-ins, exact enough in f32 on every
// adapter (math.wgsl's f64 scalings by 2^±512 do not fit f32). Same names and arguments.

fn sin_cos(x: real) -> vec2<real> {
    return vec2<real>(sin(x), cos(x));
}

fn exp_f64(x: real) -> real {
    return exp(x);
}

fn log_f64(x: real) -> real {
    return log(x);
}

fn pow_f64(x: real, y: real) -> real {
    let p = exp_f64(y * log_f64(select(x, 1.0, x <= 0.0)));
    return select(select(p, 0.0, x <= 0.0), 1.0, y == 0.0);
}

fn atan_f64(x: real) -> real {
    return atan(x);
}

fn atan2_f64(y: real, x: real) -> real {
    if y == 0.0 {
        return select(y, 3.14159265358979, x < 0.0);
    }
    return atan2(y, x);
}
