//! `bladesail validate chapter2`: the classical stiffness, actuation and mass constants the
//! thesis prints for its Ch. 2 validation cases (Tables 2.5–2.16, its own "Present" column
//! unless noted) and for the IATR blade section of Ch. 9 (Eqs. 9.2–9.6), against the analysis of
//! the built-in section files `sweeps/sections/*.toml`. The Vlasov terms, whose sectorial origin
//! the thesis does not give, and the IATR's shear-flow couplings stay in docs/section.md's table.
//!
//! A number is reproduced within its row's tolerance: 0.1 % where the thesis's theory is this
//! tool's, 1 % for the open C-channel's bending and against UM/VABS, 2 % for the IATR, whose
//! layup Table 9.1 gives only to its printed digits. Where the
//! thesis disagrees with its own inputs or with UM/VABS, the row says so and compares with the
//! number the inputs give (docs/section.md, notes (a)–(e)).

use super::{number_check, ChapterChecks, ValidateOptions};
use crate::commands::builtin_input;
use crate::error::Result;
use crate::input::section::analyze_file;
use crate::section::SectionProperties;
use std::collections::BTreeMap;

/// A constant of the analysis.
#[derive(Clone, Copy)]
enum Quantity {
    /// `stiffness_4x4[i][j]`, on `[γ11, κ1, κ2, κ3]`.
    Stiffness(usize, usize),
    /// `actuation[i]`, `[F1, M1, M2, M3]` at the file's voltages.
    Actuation(usize),
    /// The Vlasov bimoment `|M5a|` at the file's voltages (open sections).
    Bimoment,
    MassPerLength,
    /// The mass centre's x2.
    MassCentreX2,
    IFlap,
    ILag,
}

impl Quantity {
    fn of(self, p: &SectionProperties) -> f64 {
        match self {
            Quantity::Stiffness(i, j) => p.stiffness_4x4[i][j],
            Quantity::Actuation(i) => p.actuation[i],
            Quantity::Bimoment => p
                .warping
                .as_ref()
                .map_or(f64::NAN, |w| w.actuation_5[4].abs()),
            Quantity::MassPerLength => p.mass_per_length_kg_m,
            Quantity::MassCentreX2 => p.cg_offset_m[0],
            Quantity::IFlap => p.i_flap_kg_m,
            Quantity::ILag => p.i_lag_kg_m,
        }
    }
}

/// The C-channel of Table 2.9 is printed in lb and in; the file is SI.
const LB_N: f64 = 4.4482216152605;
const IN_M: f64 = 0.0254;

/// One printed number: the row's id, the section file, what and where (the thesis's words),
/// the value, the quantity, the factor from our SI value to the thesis's unit, the tolerance.
type Row = (
    &'static str,
    &'static str,
    &'static str,
    f64,
    Quantity,
    f64,
    f64,
);

/// Where the thesis's theory is this tool's: 0.1 %.
const CLOSE: f64 = 1e-3;
/// The open C-channel against the thesis's flap bending and against UM/VABS: 1 %.
const OPEN: f64 = 0.01;
/// The IATR, whose layup Table 9.1 gives to its printed digits only: 2 %.
const IATR: f64 = 0.02;

#[rustfmt::skip]
fn rows() -> Vec<Row> {
    use Quantity::*;
    let lb_in2 = 1.0 / (LB_N * IN_M * IN_M);
    vec![
        ("BB1-S11", "bb1.toml", "BB1 S11 = 5.518e6 N (Table 2.5)", 5.518e6, Stiffness(0, 0), 1.0, CLOSE),
        ("BB1-S22", "bb1.toml", "BB1 S22 = 54.08 N·m² (Table 2.5)", 54.08, Stiffness(1, 1), 1.0, CLOSE),
        ("BB1-S33", "bb1.toml", "BB1 S33 = 474.2 N·m² (Table 2.5)", 474.2, Stiffness(2, 2), 1.0, CLOSE),
        ("BB1-S44", "bb1.toml", "BB1 S44 = 629.1 N·m² (Table 2.5)", 629.1, Stiffness(3, 3), 1.0, CLOSE),
        ("BB1-F1a", "bb1.toml", "BB1 F1a = 35.039 N (Table 2.5)", 35.039, Actuation(0), 1.0, CLOSE),
        ("BB1-M1a", "bb1.toml", "BB1 M1a = 1.684 N·m (Table 2.5)", 1.684, Actuation(1), 1.0, CLOSE),
        ("BB2t-S11", "bb2t.toml", "BB2t S11 = 9.973e5 N (Table 2.6)", 9.973e5, Stiffness(0, 0), 1.0, CLOSE),
        ("BB2t-S22", "bb2t.toml", "BB2t S22 = 163.4 N·m² (Table 2.6)", 163.4, Stiffness(1, 1), 1.0, CLOSE),
        ("BB2t-S33", "bb2t.toml", "BB2t S33 = 101.7 N·m² (Table 2.6)", 101.7, Stiffness(2, 2), 1.0, CLOSE),
        ("BB2t-S44", "bb2t.toml", "BB2t S44 = 97.69 N·m² (Table 2.6)", 97.69, Stiffness(3, 3), 1.0, CLOSE),
        ("BB2t-M1a", "bb2t.toml", "BB2t M1a = 2.203 N·m (Table 2.6)", 2.203, Actuation(1), 1.0, CLOSE),
        ("BB2st-S11", "bb2st.toml", "BB2st S11 = 9.973e5 N (Table 2.7)", 9.973e5, Stiffness(0, 0), 1.0, CLOSE),
        ("BB2st-S22", "bb2st.toml", "BB2st S22 = 218.2 N·m² (Table 2.7)", 218.2, Stiffness(1, 1), 1.0, CLOSE),
        ("BB2st-S33", "bb2st.toml", "BB2st S33 = 101.7 N·m² (Table 2.7)", 101.7, Stiffness(2, 2), 1.0, CLOSE),
        ("BB2st-S44", "bb2st.toml", "BB2st S44 = 97.69 N·m² (Table 2.7)", 97.69, Stiffness(3, 3), 1.0, CLOSE),
        ("BB2st-M1a", "bb2st.toml", "BB2st M1a = 2.709 N·m (Table 2.7)", 2.709, Actuation(1), 1.0, CLOSE),
        ("I-S11", "ibeam_1.toml", "active I-beam S11 = 2.183e8 N (Table 2.14)", 2.183e8, Stiffness(0, 0), 1.0, CLOSE),
        ("I-S22", "ibeam_1.toml", "active I-beam S22 = 201.7 N·m² (Table 2.14)", 201.7, Stiffness(1, 1), 1.0, CLOSE),
        ("I-S33", "ibeam_1.toml", "active I-beam S33 = 4.233e5 N·m² (Table 2.14)", 4.233e5, Stiffness(2, 2), 1.0, CLOSE),
        ("I-S44", "ibeam_1.toml", "active I-beam S44 = 9.912e4 N·m² (Table 2.14)", 9.912e4, Stiffness(3, 3), 1.0, CLOSE),
        // Both thesis codes sit 3.9 % above Table 2.2's own inputs (E·d111·V/d_e·A = 22.5 kN).
        ("I-F1a", "ibeam_1.toml", "active I-beam (I) F1a = 2.338e4 N (Table 2.14; 3.9 % above what Table 2.2's electrode spacing 1.143 mm gives, docs/section.md note (a))", 2.338e4, Actuation(0), 1.0, CLOSE),
        ("I-M5a", "ibeam_2.toml", "active I-beam (II) |M5a| = 31.577 N·m² (Table 2.15; the same input gap as F1a)", 31.577, Bimoment, 1.0, CLOSE),
        ("C-S11", "channel_isotropic.toml", "isotropic C-channel S11 = 3.016e11 lb (Table 2.9)", 3.016e11, Stiffness(0, 0), 1.0 / LB_N, CLOSE),
        ("C-S22", "channel_isotropic.toml", "isotropic C-channel S22 = 1.547e11 lb·in² (Table 2.9)", 1.547e11, Stiffness(1, 1), lb_in2, CLOSE),
        ("C-S33", "channel_isotropic.toml", "isotropic C-channel S33 = 1.216e13 lb·in² (Table 2.9)", 1.216e13, Stiffness(2, 2), lb_in2, OPEN),
        // The thesis's own S44 is 16 % above both UM/VABS and this tool (Tables 2.9–2.10).
        ("C-S44", "channel_isotropic.toml", "isotropic C-channel S44 = 2.769e13 lb·in² (Table 2.9; UM/VABS 2.340e13, docs/section.md note (b))", 2.769e13, Stiffness(3, 3), lb_in2, CLOSE),
        ("C-S44-VABS", "channel_isotropic.toml", "isotropic C-channel S44 = 2.340e13 lb·in² (UM/VABS, Table 2.9)", 2.340e13, Stiffness(3, 3), lb_in2, OPEN),
        ("AC-S11", "channel_active.toml", "active C-channel S11 = 1.880e8 N (Table 2.16)", 1.880e8, Stiffness(0, 0), 1.0, CLOSE),
        ("AC-S22", "channel_active.toml", "active C-channel S22 = 271.1 N·m² (Table 2.16)", 271.1, Stiffness(1, 1), 1.0, CLOSE),
        ("AC-S44", "channel_active.toml", "active C-channel S44 = 4.385e5 N·m² (Table 2.16)", 4.385e5, Stiffness(3, 3), 1.0, CLOSE),
        ("AC-M3a", "channel_active.toml", "active C-channel M3a = −937.7 N·m (Table 2.16; the I-beam's input gap again, docs/section.md note (a))", -937.7, Actuation(3), 1.0, CLOSE),
        ("IATR-S11", "iatr_afc.toml", "IATR EA = 5.1734e6 N (Eq. 9.2)", 5.1734e6, Stiffness(0, 0), 1.0, IATR),
        ("IATR-S14", "iatr_afc.toml", "IATR S14 = −2.841e4 N·m (Eq. 9.2)", -2.841e4, Stiffness(0, 3), 1.0, IATR),
        ("IATR-S33", "iatr_afc.toml", "IATR EI flap = 245.17 N·m² (Eq. 9.2)", 245.17, Stiffness(2, 2), 1.0, IATR),
        ("IATR-S44", "iatr_afc.toml", "IATR EI lag = 2593 N·m² (Eq. 9.2)", 2593.0, Stiffness(3, 3), 1.0, IATR),
        // The layup of Table 9.1 gives 142.5 N·m² here and in an independent prototype.
        ("IATR-S22", "iatr_afc.toml", "IATR GJ = 21.0032 N·m² (Eq. 9.2; the layup of Table 9.1 gives ≈ 142, docs/section.md note (e))", 21.0032, Stiffness(1, 1), 1.0, IATR),
        ("IATR-mass", "iatr_afc.toml", "IATR mass = 0.3969 kg/m (Eq. 9.5)", 0.3969, MassPerLength, 1.0, IATR),
        ("IATR-x2", "iatr_afc.toml", "IATR mass centre x2 = 0.0025 m (Eq. 9.6)", 0.0025, MassCentreX2, 1.0, IATR),
        ("IATR-i2", "iatr_afc.toml", "IATR I_flap = 1.84e-5 kg·m (Eq. 9.4)", 1.84e-5, IFlap, 1.0, IATR),
        ("IATR-i3", "iatr_afc.toml", "IATR I_lag = 2.585e-4 kg·m (Eq. 9.4)", 2.585e-4, ILag, 1.0, IATR),
    ]
}

/// The grid in words and the checks of Ch. 2.
pub(super) fn checks(options: &ValidateOptions) -> Result<ChapterChecks> {
    let mut analysed: BTreeMap<&str, SectionProperties> = BTreeMap::new();
    let mut checks = Vec::new();
    for (id, file, thesis, value, quantity, to_thesis_unit, tolerance) in rows() {
        if !analysed.contains_key(file) {
            let path = builtin_input(&options.sweeps_dir, &format!("sections/{file}"))?;
            analysed.insert(file, analyze_file(&path)?);
        }
        let ours = quantity.of(&analysed[file]) * to_thesis_unit;
        checks.push(number_check(id, thesis, value, ours, tolerance));
    }
    Ok(ChapterChecks {
        grid: format!(
            "the built-in section files sweeps/sections/ ({})",
            analysed.keys().copied().collect::<Vec<_>>().join(", ")
        ),
        checks,
    })
}
