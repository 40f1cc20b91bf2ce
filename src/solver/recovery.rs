//! Recovery of rotations and displacements from the intrinsic solution (App. C.2, Eq. C.2–C.8).

use crate::model::beam::BeamModel;
use crate::physics::beam::{section_strains, ElementLoad, NodeValues};
use crate::physics::linalg::{cayley, skew, Mat3, Vec3};

/// Which rotation carries the strained tangent over an element in Eq. C.8 ([U]: the thesis does
/// not say).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisplacementRule {
    /// The half Cayley step to the element midpoint: second order, exact for uniform curvature.
    #[default]
    Midpoint,
    /// The element's end-node rotation: first order; reproduces the thesis's Table 4.2 values
    /// with 40 elements.
    EndNode,
}

/// Deformed geometry of a beam in its root frame.
#[derive(Clone, Debug)]
pub struct DeformedShape {
    /// Deformed frame at each node (B components → root components), N + 1 entries.
    pub node_frame: Vec<Mat3>,
    /// Displacement of each node from its undeformed position, root components.
    pub node_displacement_m: Vec<Vec3>,
}

impl DeformedShape {
    pub fn tip_displacement_m(&self) -> Vec3 {
        *self.node_displacement_m.last().expect("a beam has nodes")
    }

    /// The elastic rotation of the tip `C^{Bb}` as a rotation vector in root components.
    pub fn tip_rotation(&self, model: &BeamModel) -> Vec3 {
        let rot = self.tip_elastic_rotation(model);
        crate::physics::linalg::rotation_vector(&rot)
    }

    /// `C^{Bb}` at the tip, rotating the undeformed tip frame into the deformed one (root comps).
    pub fn tip_elastic_rotation(&self, model: &BeamModel) -> Mat3 {
        let n = model.element_count();
        let undeformed_tip = model.frame_at_right(n - 1);
        self.node_frame[n] * undeformed_tip.transpose()
    }

    /// Elastic tip twist `θ = atan2(C^{Bb}_23, C^{Bb}_33)` in the undeformed tip frame (Eq. C.7).
    pub fn tip_twist_rad(&self, model: &BeamModel) -> f64 {
        let n = model.element_count();
        let undeformed_tip = model.frame_at_right(n - 1);
        // C^{Bb} in b components: b-comps → B-comps.
        let c_bb = self.node_frame[n].transpose() * undeformed_tip;
        c_bb[(1, 2)].atan2(c_bb[(2, 2)])
    }
}

/// Eq. C.2–C.8: the Cayley recursion of `C^{Ba}` from the root frame `root_frame` (deformed
/// B at node 0, root components), and the displacements by the chosen rule. `midpoints` are the
/// element midpoint values, `loads` their actuation.
pub fn recover_shape(
    model: &BeamModel,
    midpoints: &[NodeValues],
    loads: &[ElementLoad],
    root_frame: Mat3,
    rule: DisplacementRule,
) -> DeformedShape {
    let n = model.element_count();
    let mut node_frame = Vec::with_capacity(n + 1);
    let mut node_displacement_m = Vec::with_capacity(n + 1);
    let mut frame = root_frame;
    let mut u = Vec3::zeros();
    node_frame.push(frame);
    node_displacement_m.push(u);
    for k in 0..n {
        let e = &model.elements[k];
        if k > 0 {
            frame *= model.elements[k - 1].frame_break;
        }
        let strain = section_strains(e, &midpoints[k], &loads[k]);
        let gamma: Vec3 = strain.fixed_rows::<3>(0).into_owned();
        let big_k = e.curvature + strain.fixed_rows::<3>(3);
        let step = cayley(&(skew(&big_k) * e.length_m)).transpose();
        let carrying = match rule {
            DisplacementRule::Midpoint => {
                frame * cayley(&(skew(&big_k) * (0.5 * e.length_m))).transpose()
            }
            DisplacementRule::EndNode => frame * step,
        };
        let r0_step = model.node_position_m[k + 1] - model.node_position_m[k];
        u += carrying * (Vec3::x() + gamma) * e.length_m - r0_step;
        frame *= step;
        node_frame.push(frame);
        node_displacement_m.push(u);
    }
    DeformedShape {
        node_frame,
        node_displacement_m,
    }
}
