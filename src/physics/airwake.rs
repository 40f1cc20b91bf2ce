//! Ship airwake models: the air velocity (m/s) at a point near the rotor at time t
//! (Ch. 1 Eqs. 1.1–1.3, Ch. 9 Eqs. 9.13–9.17; docs/environment.md). One-way coupling: the rotor
//! does not change the airwake.
//!
//! **Frame.** Velocities and points are in the ship (deck) frame S: x to the bow, y to port, z up
//! (normal to the deck), origin at the rotor hub for points. The returned vector is the velocity
//! *of the air* (the direction it moves) relative to the ocean frame I, which moves steadily
//! with the ship's mean course and speed, in ship axes; the solver subtracts the blade section's
//! own inertial velocity, which holds the ship's oscillatory surge, sway and heave rates
//! (Eq. 3.102) — so they blow on the blade, as in the thesis (Eq. 5.7 with Eq. 9.13: the wind
//! is carried from the ocean frame into ship axes by C^SI alone). [`AirTranslation`] names the
//! other choice, an airwake carried along by those rates.
//!
//! **Wind over deck.** `wod_deg` is the direction the relative wind comes *from*, clockwise from
//! the bow seen from above (0° head wind, 90° from starboard, 270° from port); in S the
//! free stream is V(−cos ψ_WOD, sin ψ_WOD, 0) (Eq. 9.13 with no ship motion), so it blows toward
//! ŵ = (−cos ψ_WOD, sin ψ_WOD).
//!
//! Models (`model = …`):
//! * `horizontal`: the free stream only.
//! * `constant`: free stream plus a uniform vertical gust +κV.
//! * `step`: free stream plus +κV over the windward half of the disc (r·ŵ < 0), 0 leeward
//!   (`step_shape = "windward_half"`, default [U]) or −κV leeward (`"antisymmetric"`).
//! * `linear` (Newman, Eqs. 1.1–1.3, the thesis's baseline): V_z linear along the wind, ±κV at
//!   the disc edges, zero on the cross-wind diameter. Its sign is [`GustSign`]: by default the
//!   literal Eq. 1.3, V_z = κVx·sin(β − (π/2 − ψ_wind)) = −κVx·cos(β + ψ_WOD) with x = r/R and
//!   the blade azimuth β from the bow counter-clockwise, i.e. V_z = +κV (r·ŵ)/R: **downwash
//!   −κV at the windward edge**, upwash +κV at the leeward edge (`gust_sign =
//!   "literal_eq_1_3"`). `gust_sign = "cliff_edge"` is the opposite picture (upwash windward).
//! * `ship_linear` (Eqs. 9.13, 9.15, 9.16): the inertial wind rotated into the moving ship frame,
//!   V^S = C^{SI}(−V cos ψ_WOD, V sin ψ_WOD, 0); the linear pattern at the local WOD
//!   ψ_L = atan2(V_y, −V_x) (Eq. 9.15), weighted by |sin ψ_L| so the cliff-edge gust vanishes for
//!   bow and stern winds and peaks for beam winds, plus V^S_z (Eq. 9.16), with the sign of
//!   [`GustSign`] as for `linear` (windward down by default). [U] The literal
//!   Eq. 9.16 weight sin α, with α as the thesis's arctan gives it, flips the gust's sign for
//!   starboard winds; `gust_weight = "literal_eq_9_16"` reproduces it.
//! * `crossflow`: a parametric cliff-edge cross-flow with deck-roll dependence — a documented
//!   **substitute** for A. S. Wall's measured model, whose tables are not available.
//!   Beam wind only (V_Y = V sin(ψ_WOD + yaw), Eq. 9.14) with the instantaneous roll; the axial
//!   component is V^S_x plus the ship speed (§9.3.2).
//! * `grid`: a user's gridded airwake (CFD or wind tunnel): x, y, z, u, v, w on a regular grid,
//!   CSV or Parquet, trilinearly interpolated.
//!
//! Every model may add perfectly correlated turbulence (`[…turbulence]`, see
//! [`super::turbulence`]): u along ŵ, v along ẑ × ŵ, w along z, delayed by (r·ŵ)/V.
//!
//! Ship speed (`ship_speed_kn`, default 0) adds −U_ship to V_x (the ship steams bow-first into
//! still air). [U] The thesis adds it for the experimental airwake (§9.3.2); here it is applied
//! to every analytic model, so leave it 0 where `wind_kn` is already the wind over the deck. A
//! grid holds the air relative to the deck with the ship's speed in it: the input refuses
//! `ship_speed_kn` there.

use super::linalg::Vec3;
use super::ship_motion::ShipState;
use super::turbulence::Turbulence;
use serde::Deserialize;

/// The thesis's only gust factor (Ch. 9, Tables 9.6–9.9).
pub const THESIS_GUST_FACTOR: f64 = 0.25;

/// Airwake model names (the `model` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(try_from = "String")]
pub enum AirwakeModel {
    Horizontal,
    Constant,
    Step,
    Linear,
    ShipLinear,
    Crossflow,
    Grid,
}

const MODEL_NAMES: [(&str, AirwakeModel); 7] = [
    ("horizontal", AirwakeModel::Horizontal),
    ("constant", AirwakeModel::Constant),
    ("step", AirwakeModel::Step),
    ("linear", AirwakeModel::Linear),
    ("ship_linear", AirwakeModel::ShipLinear),
    ("crossflow", AirwakeModel::Crossflow),
    ("grid", AirwakeModel::Grid),
];

impl TryFrom<String> for AirwakeModel {
    type Error = String;
    fn try_from(name: String) -> std::result::Result<Self, String> {
        MODEL_NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| *m)
            .ok_or_else(|| {
                let names: Vec<&str> = MODEL_NAMES.iter().map(|(n, _)| *n).collect();
                format!(
                    "key `model`: unknown airwake model `{name}`; allowed: {}",
                    names.join(", ")
                )
            })
    }
}

impl AirwakeModel {
    pub fn name(self) -> &'static str {
        MODEL_NAMES.iter().find(|(_, m)| *m == self).unwrap().0
    }
    /// Whether the model has a vertical gust scaled by the gust factor κ.
    pub fn uses_gust_factor(self) -> bool {
        matches!(
            self,
            AirwakeModel::Constant
                | AirwakeModel::Step
                | AirwakeModel::Linear
                | AirwakeModel::ShipLinear
        )
    }
}

/// Leeward half of the `step` model. [U] The thesis's figure is lost (Fig. 1.11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepShape {
    /// +κV windward, 0 leeward.
    #[default]
    WindwardHalf,
    /// +κV windward, −κV leeward.
    Antisymmetric,
}

/// Which side of the disc the linear airwakes (`linear`, `ship_linear`) push down.
///
/// The thesis's Eq. 1.3 reads V_z = κVx·sin(β − (π/2 − ψ_wind)) = −κVx·cos(β + ψ_wind), with
/// WOD clockwise from the bow (Eq. 9.13) and the blade azimuth β counter-clockwise from the bow:
/// at the windward disc edge β = −ψ_wind it gives V_z = −κV, a downwash. The Ch. 9 results
/// follow this sign (upward tip deflections much smaller than downward ones; the 60 kn / 270°
/// history of Fig. 9.14 on its flap stop early and striking the droop stop later), so it is the
/// default; the opposite "cliff-edge" picture of an upwash over the windward deck edge is kept
/// as an option.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GustSign {
    /// Eq. 1.3 as printed: −κV at the windward edge, +κV at the leeward edge.
    #[default]
    #[serde(rename = "literal_eq_1_3")]
    LiteralEq13,
    /// +κV at the windward edge, −κV at the leeward edge.
    CliffEdge,
}

impl GustSign {
    /// The vertical gust at the windward disc edge over κV: −1 for Eq. 1.3, +1 cliff-edge.
    pub fn windward_edge(self) -> f64 {
        match self {
            GustSign::LiteralEq13 => -1.0,
            GustSign::CliffEdge => 1.0,
        }
    }
}

/// Whether the air translates with the ship's oscillatory motion (`air_translation`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AirTranslation {
    /// The air stays in the ocean frame: the ship's surge, sway and heave rates are relative
    /// wind on the blade (Eq. 5.7's section velocity is inertial, Eq. 9.13 moves the wind into
    /// ship axes by C^SI only). The thesis's reading.
    #[default]
    Ocean,
    /// The air moves with the ship's translation (C^SI·V_ship added to it), so those rates
    /// cancel from the relative wind; the ship's rotation still blows on the blade.
    WithShip,
}

/// The beam-wind weight of `ship_linear` (Eq. 9.16).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GustWeight {
    /// |sin ψ_L|: the thesis's stated intent for Eq. 9.16 (recommended reading).
    #[default]
    AbsSin,
    /// −sin ψ_L: the literal Eq. 9.16 with α = ψ_L + π (gust sign flips for starboard winds).
    #[serde(rename = "literal_eq_9_16")]
    LiteralEq916,
}

/// Parameters of the `crossflow` substitute (all [U, invented]); lengths in units of
/// `length_scale_m` unless the key says metres. In deck coordinates η = downwind distance from
/// the windward deck edge and ζ = height above the deck (both / h), and with φ_w the roll that
/// raises the windward edge (deg):
///
/// * lateral V_η/V_Y = 1 − D(φ_w) exp(−ζ/δ(η)), δ = δ₀ + s·η, D = max(D₀ − D₁φ_w, 0) (separation
///   bubble deficit, reverse flow where D > 1);
/// * vertical V_ζ/V_Y = U(φ_w) exp(−η/λ) g(ζ) − W(φ_w), U = max(U₀ − U₁φ_w, 0), W = W₁ max(φ_w, 0),
///   g(ζ) = (ζ/ζ_p) exp(1 − ζ/ζ_p) (cliff-edge upwash peaking at ζ_p, uniform downwash for a
///   raised windward edge);
/// * axial: V^S_x − U_ship.
///
/// Ship roll is positive starboard-down (right-handed about the bow axis); for a wind from
/// starboard φ_w = −roll, from port φ_w = +roll (mirror rule y → −y, φ → −φ, [U]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrossflowSpec {
    /// h, m: normalizing length (hangar height or deck half-width; 1 m ≈ 6 m full scale /6).
    pub length_scale_m: f64,
    /// Half the deck width, m (the windward edge is at y = ∓ this).
    pub deck_half_width_m: f64,
    /// Hub height above the deck, m (5 m full scale /6).
    pub hub_height_m: f64,
    /// Hub lateral position from the deck centreline, m, + to port.
    pub hub_offset_m: f64,
    /// Fixed roll of the airwake alone, added to the ship's roll, deg. The ship, gravity and
    /// the hub do not see it: a rolled ship (Table 9.11's fixed deck roll) is a `constant`
    /// ship motion with this left 0.
    pub deck_roll_deg: f64,
    pub upwash_level: f64,
    pub upwash_gain_per_deg: f64,
    pub downwash_gain_per_deg: f64,
    pub deficit_level: f64,
    pub deficit_gain_per_deg: f64,
    pub bubble_thickness: f64,
    pub bubble_growth: f64,
    pub upwash_decay: f64,
    pub upwash_peak_height: f64,
}

impl Default for CrossflowSpec {
    fn default() -> Self {
        CrossflowSpec {
            length_scale_m: 1.0,
            deck_half_width_m: 1.0,
            hub_height_m: 0.83,
            hub_offset_m: 0.0,
            deck_roll_deg: 0.0,
            // ≈ κ at 0°, ≈ 0.45 V at −20°, downwash ≈ 0.15 V at +10° (placeholders).
            upwash_level: 0.25,
            upwash_gain_per_deg: 0.01,
            downwash_gain_per_deg: 0.015,
            deficit_level: 0.3,
            deficit_gain_per_deg: 0.02,
            bubble_thickness: 0.3,
            bubble_growth: 0.1,
            upwash_decay: 2.0,
            upwash_peak_height: 0.75,
        }
    }
}

/// The model-specific part of an [`Airwake`] (read with [`Airwake::vertical`]): the vertical
/// velocity law of the deck patterns and `ship_linear`, the whole velocity of `crossflow` and
/// `grid`.
#[derive(Debug, Clone, PartialEq)]
pub enum Vertical {
    /// V_z = a + b·s + c·\[s < 0\] with s = (r·ŵ)/R: covers horizontal, constant, step and
    /// linear without branching per step; a, b, c in m/s.
    Pattern {
        a: f64,
        b: f64,
        c: f64,
    },
    /// `ship_linear`: the gust factor κ (dimensionless), its sign and the beam-wind weight.
    ShipLinear {
        kappa: f64,
        sign: GustSign,
        weight: GustWeight,
    },
    Crossflow(Crossflow),
    Grid(Grid),
}

/// A validated `crossflow` substitute: its parameters and the constants derived from them.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossflow {
    p: CrossflowSpec,
    inv_h: f64,
    deck_roll_rad: f64,
}

/// A validated airwake, ready to be evaluated per point and step.
#[derive(Debug, Clone, PartialEq)]
pub struct Airwake {
    model: AirwakeModel,
    wind_m_s: f64,
    wod_rad: f64,
    /// Horizontal unit vector the wind blows toward, in S with no ship motion.
    toward: [f64; 2],
    ship_speed_m_s: f64,
    inv_radius: f64,
    vertical: Vertical,
    turbulence: Option<Turbulence>,
    /// The time over which the wind comes up from calm ([`Airwake::onset_factor`]); 0: it is
    /// there in full from t = 0.
    onset_s: f64,
    air_translation: AirTranslation,
}

impl Airwake {
    /// The deterministic models (horizontal, constant, step, linear) in code form, for tests and
    /// tools: wind `wind_m_s` from `wod_deg`, gust factor `kappa`, rotor radius `radius_m`;
    /// `step_shape` shapes `step`, `gust_sign` signs `linear`.
    pub fn deck(
        model: AirwakeModel,
        wind_m_s: f64,
        wod_deg: f64,
        kappa: f64,
        radius_m: f64,
        step_shape: StepShape,
        gust_sign: GustSign,
    ) -> Self {
        let wod_rad = wod_deg.to_radians();
        let g = kappa * wind_m_s;
        let (a, b, c) = match model {
            AirwakeModel::Constant => (g, 0.0, 0.0),
            // V_z = b·s with s = (r·ŵ)/R = −1 at the windward edge.
            AirwakeModel::Linear => (0.0, -g * gust_sign.windward_edge(), 0.0),
            AirwakeModel::Step => match step_shape {
                StepShape::WindwardHalf => (0.0, 0.0, g),
                StepShape::Antisymmetric => (-g, 0.0, 2.0 * g),
            },
            _ => (0.0, 0.0, 0.0),
        };
        Self::with_vertical(
            model,
            wind_m_s,
            wod_rad,
            radius_m,
            Vertical::Pattern { a, b, c },
        )
    }

    /// An airwake of `model` with the model-specific part `vertical`: wind `wind_m_s` from
    /// `wod_rad`, for a rotor of radius `radius_m`; no ship speed, turbulence or onset.
    pub fn with_vertical(
        model: AirwakeModel,
        wind_m_s: f64,
        wod_rad: f64,
        radius_m: f64,
        vertical: Vertical,
    ) -> Self {
        Airwake {
            model,
            wind_m_s,
            wod_rad,
            toward: [-wod_rad.cos(), wod_rad.sin()],
            ship_speed_m_s: 0.0,
            inv_radius: 1.0 / radius_m,
            vertical,
            turbulence: None,
            onset_s: 0.0,
            air_translation: AirTranslation::Ocean,
        }
    }

    /// This airwake with the ship steaming at `ship_speed_m_s` (−U_ship added to V_x).
    pub fn with_ship_speed(mut self, ship_speed_m_s: f64) -> Self {
        self.ship_speed_m_s = ship_speed_m_s;
        self
    }

    /// This airwake with `turbulence` added to every model.
    pub fn with_turbulence(mut self, turbulence: Turbulence) -> Self {
        self.turbulence = Some(turbulence);
        self
    }

    /// This airwake with the wind coming up over `onset_s` ([`Airwake::onset_factor`]).
    pub fn with_onset(mut self, onset_s: f64) -> Self {
        self.onset_s = onset_s;
        self
    }

    /// This airwake with the air translating as `air_translation` says.
    pub fn with_air_translation(mut self, air_translation: AirTranslation) -> Self {
        self.air_translation = air_translation;
        self
    }

    /// The velocity the air takes from the ship's oscillatory translation, in ship axes: zero in
    /// the ocean frame (the default), C^SI·V_ship when it moves with the ship.
    pub fn carried_velocity(&self, ship: &ShipState) -> Vec3 {
        match self.air_translation {
            AirTranslation::Ocean => Vec3::zeros(),
            AirTranslation::WithShip => ship.rotation_si() * ship.velocity_m_s,
        }
    }

    /// The wind's onset time, s (0: a step at t = 0).
    pub fn onset_s(&self) -> f64 {
        self.onset_s
    }

    /// The fraction of the air velocity present at `t_s`: a half-cosine from 0 at t = 0 to 1
    /// at the onset time, then 1. The thesis starts its wind in full at t = 0 (its three
    /// seconds of "initialization" before the run-up settle the blade in it, §9.3): that is
    /// the default, onset 0.
    pub fn onset_factor(&self, t_s: f64) -> f64 {
        if t_s < self.onset_s {
            0.5 * (1.0 - (std::f64::consts::PI * t_s / self.onset_s).cos())
        } else {
            1.0
        }
    }

    /// The wind as it settles: no turbulence, no onset.
    fn settled(&self) -> Airwake {
        let mut quiet = self.clone();
        quiet.turbulence = None;
        quiet.onset_s = 0.0;
        quiet
    }

    pub fn model(&self) -> AirwakeModel {
        self.model
    }

    /// Free-stream speed, m/s.
    pub fn wind_m_s(&self) -> f64 {
        self.wind_m_s
    }

    /// ψ_WOD, rad: the direction the wind comes from, clockwise from the bow.
    pub fn wod_rad(&self) -> f64 {
        self.wod_rad
    }

    /// ŵ = (−cos ψ_WOD, sin ψ_WOD): the horizontal unit vector in S (x, y) the wind blows
    /// toward with no ship motion.
    pub fn toward(&self) -> [f64; 2] {
        self.toward
    }

    /// The ship's speed U_ship, m/s (subtracted from V_x).
    pub fn ship_speed_m_s(&self) -> f64 {
        self.ship_speed_m_s
    }

    /// 1/R, 1/m: the inverse rotor radius that scales the deck patterns' s = (r·ŵ)/R.
    pub fn inv_radius_per_m(&self) -> f64 {
        self.inv_radius
    }

    /// The model-specific part: pattern coefficients, `ship_linear` gust, crossflow or grid.
    pub fn vertical(&self) -> &Vertical {
        &self.vertical
    }

    /// The turbulence added to every model, if any.
    pub fn turbulence(&self) -> Option<&Turbulence> {
        self.turbulence.as_ref()
    }

    /// The air velocity in S at `point_m` (relative to the hub, in S) at time `t_s`, with the
    /// ship in state `ship` (pass `ShipState::default()` without ship motion).
    pub fn velocity(&self, t_s: f64, point_m: &Vec3, ship: &ShipState) -> Vec3 {
        let [wx, wy] = self.toward;
        let v = self.wind_m_s;
        let mut out = match &self.vertical {
            Vertical::Pattern { a, b, c } => {
                let s = (point_m.x * wx + point_m.y * wy) * self.inv_radius;
                let windward = if s < 0.0 { 1.0 } else { 0.0 };
                Vec3::new(
                    v * wx - self.ship_speed_m_s,
                    v * wy,
                    a + b * s + c * windward,
                )
            }
            Vertical::ShipLinear {
                kappa,
                sign,
                weight,
            } => {
                // Eq. 9.13, then the linear pattern along the local wind (its direction is
                // (−cos ψ_L, sin ψ_L) = (V_x, V_y)/|V_h|, Eq. 9.15) weighted per Eq. 9.16.
                let vs = ship.rotation_si() * Vec3::new(v * wx, v * wy, 0.0);
                let (hx, hy) = (vs.x - self.ship_speed_m_s, vs.y);
                let h = (hx * hx + hy * hy).sqrt();
                let inv_h = if h > 0.0 { 1.0 / h } else { 0.0 };
                let w = match weight {
                    GustWeight::AbsSin => hy.abs() * inv_h,
                    GustWeight::LiteralEq916 => -hy * inv_h,
                };
                let pattern = -kappa
                    * sign.windward_edge()
                    * (point_m.x * hx + point_m.y * hy)
                    * self.inv_radius;
                Vec3::new(hx, hy, pattern * w + vs.z)
            }
            Vertical::Crossflow(cf) => {
                cf.velocity(v, self.wod_rad, self.ship_speed_m_s, point_m, ship)
            }
            Vertical::Grid(g) => g.velocity(point_m),
        };
        if let Some(turb) = &self.turbulence {
            let along = point_m.x * wx + point_m.y * wy;
            let [u, vt, w] = turb.frozen(t_s, along);
            out += Vec3::new(u * wx - vt * wy, u * wy + vt * wx, w);
        }
        out * self.onset_factor(t_s)
    }

    /// The air velocity at radius `r_m` on a blade at azimuth `psi_rad` (from the bow, in the
    /// rotor's sense `rotation`), in the disc plane — a convenience over [`Airwake::velocity`].
    pub fn velocity_at_blade(
        &self,
        t_s: f64,
        psi_rad: f64,
        r_m: f64,
        rotation: super::speed_schedule::RotationSense,
        ship: &ShipState,
    ) -> Vec3 {
        let p = rotation.disc_point(psi_rad, r_m);
        self.velocity(t_s, &Vec3::new(p[0], p[1], p[2]), ship)
    }

    /// The blade azimuth (rad, from the bow in the rotor's sense `rotation`) at which the mean
    /// vertical gust on the disc edge is most downward — station (c) of Fig. 9.24, where the
    /// dynamic actuation strategy puts its positive twist. Sampled every 0.1° at r = R, with the
    /// ship still and without turbulence.
    pub fn downwash_azimuth(&self, rotation: super::speed_schedule::RotationSense) -> f64 {
        let quiet = self.settled();
        let radius_m = 1.0 / self.inv_radius;
        let samples = 3600;
        (0..samples)
            .map(|i| {
                let psi = i as f64 * std::f64::consts::TAU / samples as f64;
                let vz = quiet
                    .velocity_at_blade(0.0, psi, radius_m, rotation, &ShipState::default())
                    .z;
                (psi, vz)
            })
            .fold((0.0, f64::INFINITY), |best, (psi, vz)| {
                if vz < best.1 {
                    (psi, vz)
                } else {
                    best
                }
            })
            .0
    }

    /// Samples this airwake (without turbulence) on a regular grid and writes it as a `grid`
    /// CSV, velocities divided by the free-stream speed (`velocity = "normalized"`). `axes` are
    /// (first, spacing, count) per axis, points relative to the hub.
    pub fn grid_csv(&self, axes: [(f64, f64, usize); 3], ship: &ShipState, header: &str) -> String {
        use std::fmt::Write;
        let quiet = self.settled();
        let mut out = String::new();
        for line in header.lines() {
            let _ = writeln!(out, "# {line}");
        }
        out.push_str("x_m,y_m,z_m,u,v,w\n");
        let inv = if self.wind_m_s > 0.0 {
            1.0 / self.wind_m_s
        } else {
            1.0
        };
        for i in 0..axes[0].2 {
            for j in 0..axes[1].2 {
                for k in 0..axes[2].2 {
                    let p = Vec3::new(
                        axes[0].0 + i as f64 * axes[0].1,
                        axes[1].0 + j as f64 * axes[1].1,
                        axes[2].0 + k as f64 * axes[2].1,
                    );
                    let u = quiet.velocity(0.0, &p, ship) * inv;
                    let _ = writeln!(
                        out,
                        "{},{},{},{:.6},{:.6},{:.6}",
                        p.x, p.y, p.z, u.x, u.y, u.z
                    );
                }
            }
        }
        out
    }
}

impl Crossflow {
    /// The substitute model with the parameters `p`.
    pub fn new(p: CrossflowSpec) -> Crossflow {
        Crossflow {
            inv_h: 1.0 / p.length_scale_m,
            deck_roll_rad: p.deck_roll_deg.to_radians(),
            p,
        }
    }

    /// The parameters as given (lengths in m, roll in deg, gains per deg).
    pub fn spec(&self) -> &CrossflowSpec {
        &self.p
    }

    /// 1/h, 1/m: the inverse of `length_scale_m`.
    pub fn inv_length_scale_per_m(&self) -> f64 {
        self.inv_h
    }

    /// The fixed deck roll `deck_roll_deg`, rad.
    pub fn deck_roll_rad(&self) -> f64 {
        self.deck_roll_rad
    }

    fn velocity(&self, v: f64, wod: f64, ship_speed: f64, p: &Vec3, ship: &ShipState) -> Vec3 {
        let q = &self.p;
        // Axial: Eq. 9.13's x component plus the ship speed; y and z of Eq. 9.13 are discarded.
        let vs = ship.rotation_si() * Vec3::new(-v * wod.cos(), v * wod.sin(), 0.0);
        let axial = vs.x - ship_speed;
        // Eq. 9.14: the beam component seen through the yaw only.
        let beam = v * (wod + ship.attitude_rad[2]).sin();
        let side = if beam < 0.0 { -1.0 } else { 1.0 };
        let roll_w = (-side * (ship.attitude_rad[0] + self.deck_roll_rad)).to_degrees();
        let eta = ((side * (q.hub_offset_m + p.y) + q.deck_half_width_m) * self.inv_h).max(0.0);
        let zeta = ((q.hub_height_m + p.z) * self.inv_h).max(0.0);
        let deficit = (q.deficit_level - q.deficit_gain_per_deg * roll_w).max(0.0);
        let delta = q.bubble_thickness + q.bubble_growth * eta;
        let lateral = 1.0 - deficit * (-zeta / delta).exp();
        let up = (q.upwash_level - q.upwash_gain_per_deg * roll_w).max(0.0);
        let down = q.downwash_gain_per_deg * roll_w.max(0.0);
        let zr = zeta / q.upwash_peak_height;
        let bump = zr * (1.0 - zr).exp();
        let vertical = up * (-eta / q.upwash_decay).exp() * bump - down;
        let b = beam.abs();
        Vec3::new(axial, side * b * lateral, b * vertical)
    }
}

// ------------------------------------------------------------------------------------------
// Gridded airwakes

/// A regular grid of velocities, trilinearly interpolated (clamped to the grid's box outside it).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    origin: [f64; 3],
    inv_spacing: [f64; 3],
    count: [usize; 3],
    /// Row-major over (x, y, z), z fastest; already multiplied by the velocity scale.
    values: Vec<[f64; 3]>,
    /// The hub in grid coordinates.
    hub: [f64; 3],
}

impl Grid {
    /// A grid from its first point, 1/spacing and point counts per axis, the velocities (z
    /// fastest, already scaled) and the hub's position in grid coordinates.
    pub fn new(
        origin: [f64; 3],
        inv_spacing: [f64; 3],
        count: [usize; 3],
        values: Vec<[f64; 3]>,
        hub: [f64; 3],
    ) -> Grid {
        Grid {
            origin,
            inv_spacing,
            count,
            values,
            hub,
        }
    }

    /// The first grid point (x, y, z), m, in the grid's coordinates.
    pub fn origin_m(&self) -> [f64; 3] {
        self.origin
    }

    /// 1/spacing per axis, 1/m (1 for an axis with one point).
    pub fn inv_spacing_per_m(&self) -> [f64; 3] {
        self.inv_spacing
    }

    /// The number of points along x, y, z.
    pub fn count(&self) -> [usize; 3] {
        self.count
    }

    /// `[u, v, w]`, m/s (already scaled), per point: index `(i * ny + j) * nz + k`, z fastest.
    pub fn values(&self) -> &[[f64; 3]] {
        &self.values
    }

    /// The hub's position (x, y, z), m, in the grid's coordinates.
    pub fn hub_m(&self) -> [f64; 3] {
        self.hub
    }

    fn velocity(&self, p: &Vec3) -> Vec3 {
        let mut idx = [0usize; 3];
        let mut frac = [0.0; 3];
        for a in 0..3 {
            let n = self.count[a];
            let x = ((self.hub[a] + p[a] - self.origin[a]) * self.inv_spacing[a])
                .clamp(0.0, (n - 1) as f64);
            let i = (x.floor() as usize).min(n.saturating_sub(2));
            idx[a] = i;
            frac[a] = if n > 1 { x - i as f64 } else { 0.0 };
        }
        let [ny, nz] = [self.count[1], self.count[2]];
        let at = |i: usize, j: usize, k: usize| self.values[(i * ny + j) * nz + k];
        let step = |a: usize| usize::from(self.count[a] > 1);
        let mut out = [0.0; 3];
        for (di, wi) in [(0, 1.0 - frac[0]), (step(0), frac[0])] {
            for (dj, wj) in [(0, 1.0 - frac[1]), (step(1), frac[1])] {
                for (dk, wk) in [(0, 1.0 - frac[2]), (step(2), frac[2])] {
                    let v = at(idx[0] + di, idx[1] + dj, idx[2] + dk);
                    let w = wi * wj * wk;
                    for c in 0..3 {
                        out[c] += w * v[c];
                    }
                }
            }
        }
        Vec3::new(out[0], out[1], out[2])
    }
}
