//! Small fixed-size algebra shared by the physics modules (App. B operators).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

pub type Vec3 = Vector3<f64>;
pub type Mat3 = Matrix3<f64>;
pub type Vec6 = SVector<f64, 6>;
pub type Mat6 = SMatrix<f64, 6, 6>;

/// The cross-product matrix `z~` of App. B (Eq. B.1): `skew(z) * b = z × b`.
#[inline]
pub fn skew(z: &Vec3) -> Mat3 {
    Matrix3::new(0.0, -z[2], z[1], z[2], 0.0, -z[0], -z[1], z[0], 0.0)
}

/// A rotation of the section by `θ` about b1 (nose up toward +b3 for θ > 0).
pub fn twist_frame(twist_rad: f64) -> Mat3 {
    let (s, c) = twist_rad.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// The Cayley map `(I + W/2)^-1 (I − W/2)` for a skew `W`: the exactly orthogonal
/// Crank–Nicolson step of `C' = −K~ C` (Eq. C.3). In closed form, with `a~ = W/2`:
/// `((1 − |a|²)·I − 2·a~ + 2·a·aᵀ)/(1 + |a|²)` (no 3×3 solve; recovery and the aerodynamics take
/// it for every element at every step).
pub fn cayley(w: &Mat3) -> Mat3 {
    let a = 0.5 * Vec3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
    let aa = a.dot(&a);
    (1.0 / (1.0 + aa))
        * ((1.0 - aa) * Mat3::identity() - 2.0 * skew(&a) + 2.0 * (a * a.transpose()))
}

/// The rotation vector (axis × angle) of a rotation matrix.
pub fn rotation_vector(c: &Mat3) -> Vec3 {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(*c);
    rot.scaled_axis()
}

/// The upper-left, upper-right, lower-left and lower-right 3×3 blocks of a 6×6 matrix.
#[inline]
pub fn blocks(m: &Mat6) -> (Mat3, Mat3, Mat3, Mat3) {
    (
        m.fixed_view::<3, 3>(0, 0).into_owned(),
        m.fixed_view::<3, 3>(0, 3).into_owned(),
        m.fixed_view::<3, 3>(3, 0).into_owned(),
        m.fixed_view::<3, 3>(3, 3).into_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form is Eq. C.3's `(I + W/2)⁻¹(I − W/2)`, and orthogonal.
    #[test]
    fn cayley_is_the_crank_nicolson_rotation() {
        for z in [
            Vec3::new(0.3, -1.2, 0.7),
            Vec3::new(1e-4, 2e-5, -3e-4),
            Vec3::new(-4.0, 0.5, 2.5),
        ] {
            let w = skew(&z);
            let i = Mat3::identity();
            let solved = (i + 0.5 * w).lu().solve(&(i - 0.5 * w)).unwrap();
            let c = cayley(&w);
            assert!((c - solved).abs().max() < 1e-14, "{z}: {c} vs {solved}");
            assert!((c.transpose() * c - i).abs().max() < 1e-14);
        }
    }
}
