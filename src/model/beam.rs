//! A beam as the solver sees it: elements with their constants and undeformed frames, root to tip.

use super::section::{damping_matrix, SectionConstants};
use crate::physics::beam::{element_rate_matrix, ElementConstants, ElementMatrix};
use crate::physics::linalg::{cayley, skew, Mat3, Vec3, Vec6};

/// One element as the input describes it.
#[derive(Clone, Debug)]
pub struct ElementSpec {
    pub length_m: f64,
    pub section: SectionConstants,
    /// Initial twist and curvature `k` (b components), constant over the element.
    pub curvature_per_m: Vec3,
    /// The element's frame at its left node, in the previous element's frame at that node
    /// (the identity but at a kink of the reference line).
    pub kink: Mat3,
}

/// Structural damping: the thesis's Rayleigh coefficients (Eq. 3.76–3.77), `η` mass- and `δ`
/// stiffness-proportional, and BeamDyn's stiffness-proportional `μ` per section component
/// (`physics::beam::element_stress_damping`; zero: none).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StructuralDamping {
    pub eta: f64,
    pub delta: f64,
    /// `[extension, shear 2, shear 3, torsion, bending 2, bending 3]`, in s.
    pub stress_mu_s: Vec6,
}

/// What is constant about one beam for all lanes of a batch.
#[derive(Clone, Debug)]
pub struct BeamModel {
    pub elements: Vec<ElementConstants>,
    pub rate_matrices: Vec<ElementMatrix>,
    /// `[F^a; M^a]` per element at the reference actuation level.
    pub actuation: Vec<Vec6>,
    pub mass_per_length: Vec<f64>,
    /// Undeformed frame of element k at its left node: b_k components → root components.
    pub frame_at_left: Vec<Mat3>,
    /// Undeformed position of each node (N + 1) in the root frame.
    pub node_position_m: Vec<Vec3>,
    /// Arc length of each node from the root.
    pub node_arc_m: Vec<f64>,
    /// BeamDyn's stiffness-proportional damping `μ`, when any.
    pub stress_damping: Option<Vec6>,
}

impl BeamModel {
    pub fn new(specs: &[ElementSpec], damping: StructuralDamping) -> BeamModel {
        let n = specs.len();
        let mut elements = Vec::with_capacity(n);
        for (k, s) in specs.iter().enumerate() {
            let frame_break = specs.get(k + 1).map_or(Mat3::identity(), |next| next.kink);
            elements.push(ElementConstants {
                length_m: s.length_m,
                compliance: s.section.compliance,
                inertia: s.section.inertia,
                damping: damping_matrix(
                    &s.section.inertia,
                    &s.section.compliance,
                    damping.eta,
                    damping.delta,
                ),
                curvature: s.curvature_per_m,
                frame_break,
            });
        }
        let rate_matrices = elements.iter().map(element_rate_matrix).collect();

        // Undeformed geometry: the Cayley recursion of App. C.2 with k alone (Eq. C.4).
        let mut frame_at_left = Vec::with_capacity(n);
        let mut node_position_m = vec![Vec3::zeros()];
        let mut node_arc_m = vec![0.0];
        let mut frame = Mat3::identity();
        for (k, s) in specs.iter().enumerate() {
            // The first element's kink places the root section in the root (hub) frame.
            frame *= s.kink;
            frame_at_left.push(frame);
            let k_skew = skew(&s.curvature_per_m) * s.length_m;
            let half = frame * cayley(&(0.5 * k_skew)).transpose();
            let tangent = half * Vec3::x();
            node_position_m.push(node_position_m[k] + tangent * s.length_m);
            node_arc_m.push(node_arc_m[k] + s.length_m);
            frame *= cayley(&k_skew).transpose();
        }
        BeamModel {
            elements,
            rate_matrices,
            actuation: specs.iter().map(|s| s.section.actuation).collect(),
            mass_per_length: specs.iter().map(|s| s.section.inertia[(0, 0)]).collect(),
            frame_at_left,
            node_position_m,
            node_arc_m,
            stress_damping: (damping.stress_mu_s != Vec6::zeros()).then_some(damping.stress_mu_s),
        }
    }

    /// Undeformed frame of element k at its right node (before any kink to the next element).
    pub fn frame_at_right(&self, k: usize) -> Mat3 {
        let e = &self.elements[k];
        self.frame_at_left[k] * cayley(&(skew(&e.curvature) * e.length_m)).transpose()
    }

    /// The root section frame b_0: b_0 components → root components.
    pub fn root_section_frame(&self) -> Mat3 {
        self.frame_at_left[0]
    }

    pub fn element_count(&self) -> usize {
        self.elements.len()
    }

    pub fn length_m(&self) -> f64 {
        *self.node_arc_m.last().unwrap_or(&0.0)
    }
}

/// The frame of a segment that starts with a kink: aft sweep `Λ` about b3 (the tip moves toward
/// the trailing edge, −b2) followed by anhedral `δ` about the swept b2 (the tip moves down, −b3).
pub fn kink_frame(sweep_rad: f64, anhedral_rad: f64) -> Mat3 {
    let (sl, cl) = sweep_rad.sin_cos();
    let (sa, ca) = anhedral_rad.sin_cos();
    let sweep = Mat3::new(cl, sl, 0.0, -sl, cl, 0.0, 0.0, 0.0, 1.0);
    let anhedral = Mat3::new(ca, 0.0, sa, 0.0, 1.0, 0.0, -sa, 0.0, ca);
    sweep * anhedral
}
