//! `bladesail beam FILE.toml`: one beam problem, written so that any beam from the literature can
//! be put down (see `docs/beam.md` for every key).

use crate::solver::beam_system::TipLoadFrame;
use crate::solver::gen_alpha::Averaging;
use crate::solver::recovery::DisplacementRule;
use serde::Deserialize;
use std::path::PathBuf;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamFile {
    /// Name of the output folder `results/<name>/` (default: the file stem).
    pub name: Option<String>,
    /// Straight segments root to tip.
    #[serde(default)]
    pub segment: Vec<SegmentSpec>,
    /// Instead of segments: a BeamDyn primary file (key points, twist) whose blade file gives
    /// the section tables.
    pub beamdyn: Option<BeamDynSpec>,
    #[serde(default)]
    pub root: RootSpec,
    #[serde(default)]
    pub load: LoadSpec,
    #[serde(default)]
    pub damping: DampingSpec,
    pub analysis: AnalysisSpec,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamDynSpec {
    /// BeamDyn primary input file (relative to this file).
    pub primary: PathBuf,
    /// Uniform elements along the reference line.
    pub elements: usize,
    /// The blade file's structural damping (`damp_type`, `mu1 … mu6`): `blade-file` takes it,
    /// `none` runs undamped.
    #[serde(default)]
    pub damping: BeamDynDamping,
}

/// Whether a BeamDyn blade takes its file's structural damping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamDynDamping {
    /// The blade file's `damp_type` and `mu1 … mu6`, as BeamDyn runs it.
    #[default]
    BladeFile,
    /// Undamped, whatever the blade file says.
    #[serde(rename = "none")]
    Undamped,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    pub length_m: f64,
    pub elements: usize,
    /// Aft sweep at the segment's start, relative to the previous segment.
    #[serde(default)]
    pub sweep_deg: f64,
    /// Anhedral (tip down) at the segment's start.
    #[serde(default)]
    pub anhedral_deg: f64,
    /// Twist of the section about the reference line at the segment's start.
    #[serde(default)]
    pub twist_deg: f64,
    /// Initial twist rate and curvatures `k` (Eq. 3.3–3.4), b components.
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub curvature_per_m: [f64; 3],
    pub section: Option<SectionSpec>,
    /// Instead of `section`: a BeamDyn blade property file (stations of 6×6 stiffness and mass
    /// matrices, η from 0 to 1 over this segment), interpolated to each element's midpoint.
    pub section_table: Option<PathBuf>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// A `bladesail section` file (relative to this file) whose computed stiffness, actuation
    /// and mass constants are used; the other keys must then be absent.
    pub from: Option<PathBuf>,
    /// 6×6 stiffness, order `[γ11, 2γ12, 2γ13, κ1, κ2, κ3]` (N, N·m, N·m²).
    #[serde(default, deserialize_with = "crate::input::exact::option_matrix")]
    pub stiffness_matrix: Option<[[f64; 6]; 6]>,
    /// Classical (shear-rigid) 4×4 stiffness with couplings, order `[γ11, κ1, κ2, κ3]`, as a
    /// cross-section analysis gives it (e.g. Eq. 9.2).
    #[serde(default, deserialize_with = "crate::input::exact::option_matrix")]
    pub classical_stiffness_matrix: Option<[[f64; 4]; 4]>,
    /// Multiplies the stiffness and the mass properties (not the actuation): the IATR's root
    /// cutoff element is the elastic blade's section × 1.5 (§9.2).
    pub scale: Option<f64>,
    pub ea_n: Option<f64>,
    pub gj_nm2: Option<f64>,
    pub ei_flap_nm2: Option<f64>,
    pub ei_lag_nm2: Option<f64>,
    /// Transverse shear stiffness; absent: shear-rigid (classical) section.
    pub ga2_n: Option<f64>,
    pub ga3_n: Option<f64>,
    pub mass_per_length_kg_m: Option<f64>,
    pub i_flap_kg_m: Option<f64>,
    pub i_lag_kg_m: Option<f64>,
    pub i_cross_kg_m: Option<f64>,
    /// Mass-centre offset (x2 chordwise toward the leading edge, x3 flapwise).
    #[serde(default, deserialize_with = "crate::input::exact::option_array")]
    pub cg_offset_m: Option<[f64; 2]>,
    /// `[F1, F2, F3, M1, M2, M3]` actuation with the section law `F = S·ε − F_a` (N, N·m).
    #[serde(default, deserialize_with = "crate::input::exact::option_array")]
    pub actuation: Option<[f64; 6]>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RootSpec {
    /// Spin about the root's e3 (the hub axis); 0: clamped.
    #[serde(default)]
    pub rpm: f64,
    /// Distance from the spin axis to the root along e1.
    #[serde(default)]
    pub hub_offset_m: f64,
}

/// `load.gravity`: a switch or a vector; anything else is refused with both forms named.
#[derive(Clone, Debug)]
pub enum GravitySpec {
    /// `true`: 9.81 m/s² along −e3 of the root frame.
    On(bool),
    /// A vector in the root frame at t = 0 (m/s²).
    Vector([f64; 3]),
}

impl<'de> Deserialize<'de> for GravitySpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct GravityVisitor;
        impl<'de> serde::de::Visitor<'de> for GravityVisitor {
            type Value = GravitySpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "true, false or a vector [x, y, z] in m/s²")
            }
            fn visit_bool<E: serde::de::Error>(self, on: bool) -> Result<GravitySpec, E> {
                Ok(GravitySpec::On(on))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<GravitySpec, A::Error> {
                crate::input::exact::from_seq(seq).map(GravitySpec::Vector)
            }
        }
        d.deserialize_any(GravityVisitor)
    }
}

impl Default for GravitySpec {
    fn default() -> Self {
        GravitySpec::On(false)
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub tip_force_n: [f64; 3],
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub tip_moment_nm: [f64; 3],
    #[serde(default)]
    pub tip_load_frame: TipLoadFrame,
    /// In a transient the tip load acts until this time and then is removed (0 with
    /// `initial_state = "steady"`: release from the deflected state); absent: it stays.
    pub tip_load_until_s: Option<f64>,
    /// Follower distributed force and moment per unit length, in B.
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub distributed_force_n_m: [f64; 3],
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub distributed_moment_nm_m: [f64; 3],
    #[serde(default)]
    pub gravity: GravitySpec,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Mass-proportional Rayleigh coefficient η (Eq. 3.76).
    #[serde(default)]
    pub eta: f64,
    /// Stiffness-proportional Rayleigh coefficient δ (Eq. 3.76).
    #[serde(default)]
    pub delta: f64,
    /// BeamDyn's stiffness-proportional damping `μ` (s) per section component, `[extension,
    /// shear 2, shear 3, torsion, bending 2, bending 3]`: the damping resultants are
    /// `μ ⊙ ([Ḟ; Ṁ] + [Ḟ^a; Ṁ^a])` (docs/theory/beam-and-solver.md).
    #[serde(default, deserialize_with = "crate::input::exact::array")]
    pub mu: [f64; 6],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AnalysisKind {
    Static,
    Modal,
    Transient,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitialState {
    /// Undeformed and at rest; gravity and loads act from t = 0 (the thesis's sudden release).
    Rest,
    /// Undeformed in rigid rotation at the root speed (the thesis's jump start, case 1(a)).
    RigidRotation,
    /// The steady solution under all loads.
    Steady,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    pub kind: AnalysisKind,
    pub dt_s: Option<f64>,
    pub t_end_s: Option<f64>,
    /// Spectral radius at infinity ρ∞ = −λ∞ ∈ [0, 1] (Eq. 4.16).
    #[serde(default = "default_rho_inf")]
    pub rho_inf: f64,
    #[serde(default)]
    pub averaging: Averaging,
    #[serde(default = "default_modes")]
    pub modes: usize,
    pub initial_state: Option<InitialState>,
    /// Nodes (0 = root) whose displacement goes to the transient history besides the tip's.
    #[serde(default)]
    pub history_nodes: Vec<usize>,
    /// Equal load increments of the static solve.
    #[serde(default = "default_load_steps")]
    pub load_steps: usize,
    #[serde(default)]
    pub displacement_rule: DisplacementRule,
    #[serde(default = "default_tolerance")]
    pub newton_tolerance: f64,
    #[serde(default = "default_iterations")]
    pub newton_max_iterations: usize,
    /// Keep the factored Jacobian while the iterations contract (modified Newton); `false` for a
    /// new Jacobian every iteration (full Newton, the thesis's).
    #[serde(default = "default_reuse")]
    pub newton_reuse_jacobian: bool,
}

fn default_reuse() -> bool {
    true
}

fn default_rho_inf() -> f64 {
    0.5
}
fn default_modes() -> usize {
    6
}
fn default_load_steps() -> usize {
    1
}
fn default_tolerance() -> f64 {
    1e-10
}
fn default_iterations() -> usize {
    20
}
