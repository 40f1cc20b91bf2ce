// Twins of src/physics/linalg.rs: small fixed-size f64 algebra (App. B operators).
//
// Vec3 and Mat3 are WGSL's vec3<f64> and mat3x3<f64> (column-major, `m[c][r]`); Vec6 and Mat6 are
// arrays, Mat6 row-major (`m[6 * r + c]`). Arrays go by pointer, as the Rust passes `&`: lavapipe's
// compiler spends ~20 s on each by-value pass of a 15×15 array (docs/gpu.md). Only +, −, × on
// f64: lavapipe's f64 transcendentals return garbage silently, and nothing here needs them.

alias Vec3 = vec3<real>;
alias Mat3 = mat3x3<real>;
alias Vec6 = array<real, 6>;
alias Mat6 = array<real, 36>;

// The four 3×3 blocks of a 6×6 matrix (Rust returns them as a tuple).
struct Blocks {
    upper_left: Mat3,
    upper_right: Mat3,
    lower_left: Mat3,
    lower_right: Mat3,
}

// The cross-product matrix z~ of App. B (Eq. B.1): skew(z) * b = z × b.
fn skew(z: Vec3) -> Mat3 {
    return Mat3(Vec3(0.0, z.z, -z.y), Vec3(-z.z, 0.0, z.x), Vec3(z.y, -z.x, 0.0));
}

// The 3×3 block of `m` whose upper-left entry is (row, col).
fn block3(m: ptr<function, Mat6>, row: u32, col: u32) -> Mat3 {
    var out: Mat3;
    for (var c = 0u; c < 3u; c++) {
        out[c] = Vec3((*m)[6u * row + col + c], (*m)[6u * (row + 1u) + col + c], (*m)[6u * (row + 2u) + col + c]);
    }
    return out;
}

fn blocks(m: ptr<function, Mat6>) -> Blocks {
    return Blocks(block3(m, 0u, 0u), block3(m, 0u, 3u), block3(m, 3u, 0u), block3(m, 3u, 3u));
}

// m · x, each row summed left to right as nalgebra does.
fn mat6_mul_vec6(m: ptr<function, Mat6>, x: Vec6) -> Vec6 {
    var v = x;
    var out: Vec6;
    for (var r = 0u; r < 6u; r++) {
        var sum: real = 0.0;
        for (var c = 0u; c < 6u; c++) {
            sum += (*m)[6u * r + c] * v[c];
        }
        out[r] = sum;
    }
    return out;
}

fn vec6_head(x: Vec6) -> Vec3 {
    return Vec3(x[0], x[1], x[2]);
}

fn vec6_tail(x: Vec6) -> Vec3 {
    return Vec3(x[3], x[4], x[5]);
}
