//! Hub speed schedules Ω(t), Ω̇(t) and the hub azimuth ψ(t) = ψ₀ + ∫Ω dt, all in closed form.
//!
//! Every profile is a list of [`Segment`]s in time order, each a hold, a half-cosine or a linear
//! change of speed. Within a segment Ω, Ω̇ and the exact integral of Ω are closed-form, and the
//! azimuth at each segment start is accumulated once when the schedule is built, so a step costs
//! one segment look-up and at most one `sin`/`cos` pair (the GPU twist uploads the segment table).
//!
//! Profiles (App. E.3, Eqs. E.3–E.4; Table 9.4):
//! * `engage`: rest until `start_s`, then Ω = (Ω_max/2)[1 − cos(π(t − t_s)/t_e)] (Table 9.4), then
//!   Ω_max. The thesis prints "(t − t_engage)" inside the cosine; only t − t_s with t_s = 3 s
//!   reproduces Tables 9.6–9.9, so the start is explicit.
//! * `disengage`: Ω_max until `start_s`, then Ω = (Ω_max/2)[1 + cos(π(t − t_s)/t_d)], then 0.
//! * `froude_rig`: the 1/12 Froude rig of App. E.3: rest, half-cosine engagement (Eq. E.3) to the
//!   hold speed, hold (30 s), linear spin-down to rest (Eq. E.4), rest.
//! * `constant`: Ω fixed (Ch. 8 sub-phases I and III).
//! * `table`: user (t, Ω) points joined linearly; Ω̇ is piecewise constant and ψ piecewise
//!   quadratic (exact integral of the piecewise-linear Ω).
//!
//! Azimuth ψ is measured from the bow (+x of the deck frame S) in the rotor's sense of rotation;
//! [`RotationSense`] maps it to a direction in S.

use serde::Deserialize;
use std::f64::consts::PI;

/// Sense of rotation of the rotor seen from above (from +z of the deck frame S). The thesis does
/// not say which; swapping it mirrors a SHOL, result(ψ_WOD) ↔ result(360° − ψ_WOD).
/// [U] Default: counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotationSense {
    #[default]
    Ccw,
    Cw,
}

impl RotationSense {
    /// +1 for counter-clockwise, −1 for clockwise (seen from above).
    pub fn sign(self) -> f64 {
        match self {
            RotationSense::Ccw => 1.0,
            RotationSense::Cw => -1.0,
        }
    }

    /// The point at radius `r_m` on the blade whose azimuth is `psi_rad`, in the deck frame S
    /// (x to the bow, y to port, z up), relative to the hub, in the disc plane.
    pub fn disc_point(self, psi_rad: f64, r_m: f64) -> [f64; 3] {
        let (s, c) = psi_rad.sin_cos();
        [r_m * c, self.sign() * r_m * s, 0.0]
    }
}

/// The hub's prescribed rotation at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HubState {
    /// Ω, rad/s (≥ 0, in the rotor's sense of rotation).
    pub omega_rad_s: f64,
    /// Ω̇, rad/s².
    pub omega_dot_rad_s2: f64,
    /// ψ = ψ₀ + ∫₀ᵗ Ω dt, rad, from the bow in the sense of rotation (not wrapped).
    pub psi_rad: f64,
}

/// How Ω changes within a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// Ω = Ω₀ + ΔΩ·(1 − cos πu)/2, u = (t − t₀)/T: zero Ω̇ at both ends.
    HalfCosine,
    /// Ω = Ω₀ + ΔΩ·u.
    Linear,
}

/// One piece of a schedule: from `t0_s` for `duration_s` (the last piece lasts for ever).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub t0_s: f64,
    pub duration_s: f64,
    pub omega0_rad_s: f64,
    pub delta_omega_rad_s: f64,
    pub shape: Shape,
    /// ψ at `t0_s` (accumulated when the schedule is built).
    pub psi0_rad: f64,
}

impl Segment {
    fn at(&self, t_s: f64) -> HubState {
        // Past its end a segment holds its final speed; before its start (only the first one,
        // for t < 0) it holds its initial speed. A zero-length or hold segment has ΔΩ = 0.
        let tau = t_s - self.t0_s;
        let span = self.duration_s.max(f64::MIN_POSITIVE);
        let u = (tau / span).clamp(0.0, 1.0);
        let (shape, integral, slope) = match self.shape {
            Shape::HalfCosine => {
                let (s, c) = (PI * u).sin_cos();
                (0.5 * (1.0 - c), 0.5 * (u - s / PI), 0.5 * PI * s)
            }
            Shape::Linear => (u, 0.5 * u * u, 1.0),
        };
        let inside = tau > 0.0 && tau < self.duration_s;
        let omega_end = self.omega0_rad_s + self.delta_omega_rad_s * shape;
        // ∫Ω over the part of the segment already run, plus the final speed for the rest.
        let psi = self.psi0_rad
            + self.omega0_rad_s * (u * self.duration_s)
            + self.delta_omega_rad_s * self.duration_s * integral
            + omega_end * (tau - u * self.duration_s);
        HubState {
            omega_rad_s: omega_end,
            omega_dot_rad_s2: if inside {
                self.delta_omega_rad_s / span * slope
            } else {
                0.0
            },
            psi_rad: psi,
        }
    }
}

/// Engagement or disengagement: the manoeuvre a dynamic actuation is locked to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Engage,
    Disengage,
}

/// The half-cosine manoeuvre of an `engage` or `disengage` profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Manoeuvre {
    pub phase: Phase,
    pub start_s: f64,
    pub duration_s: f64,
    pub omega_max_rad_s: f64,
}

impl Manoeuvre {
    /// End of the speed change, s.
    pub fn end_s(&self) -> f64 {
        self.start_s + self.duration_s
    }

    /// The time within the manoeuvre at which Ω passes `omega_rad_s` (0 ≤ Ω ≤ Ω_max). For
    /// engagement t = t_s + (t_e/π)·arccos(1 − 2Ω/Ω_max), which reproduces every t_critical of
    /// Tables 9.6–9.9 and H.1–H.3; for disengagement, by the symmetry of the half-cosines,
    /// t = 2t_s + t_d − t_engage(Ω) (Eq. 9.10 as reconstructed: 28/3 s − t_critical).
    pub fn time_at_speed(&self, omega_rad_s: f64) -> f64 {
        let ratio = (omega_rad_s / self.omega_max_rad_s).clamp(0.0, 1.0);
        let rising = self.duration_s / PI * (1.0 - 2.0 * ratio).acos();
        match self.phase {
            Phase::Engage => self.start_s + rising,
            Phase::Disengage => self.start_s + self.duration_s - rising,
        }
    }
}

/// A validated hub speed schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedSchedule {
    segments: Vec<Segment>,
    manoeuvre: Option<Manoeuvre>,
    rotation: RotationSense,
}

impl SpeedSchedule {
    /// Builds a schedule from (duration, Ω₀, ΔΩ, shape) pieces starting at t = 0; ψ accumulates
    /// from `psi0_rad`. The last piece is extended for ever at its final speed.
    pub fn from_pieces(
        pieces: &[(f64, f64, f64, Shape)],
        psi0_rad: f64,
        rotation: RotationSense,
    ) -> Self {
        let mut segments = Vec::with_capacity(pieces.len());
        let (mut t0, mut psi0) = (0.0, psi0_rad);
        for &(duration_s, omega0_rad_s, delta_omega_rad_s, shape) in pieces {
            let seg = Segment {
                t0_s: t0,
                duration_s,
                omega0_rad_s,
                delta_omega_rad_s,
                shape,
                psi0_rad: psi0,
            };
            psi0 = seg.at(t0 + duration_s).psi_rad;
            t0 += duration_s;
            segments.push(seg);
        }
        SpeedSchedule {
            segments,
            manoeuvre: None,
            rotation,
        }
    }

    /// Rest until `start_s`, half-cosine to Ω_max over `duration_s`, then Ω_max (Table 9.4).
    pub fn engage(omega_max_rad_s: f64, start_s: f64, duration_s: f64, psi0_rad: f64) -> Self {
        Self::manoeuvre(
            Phase::Engage,
            omega_max_rad_s,
            start_s,
            duration_s,
            psi0_rad,
        )
    }

    /// Ω_max until `start_s`, half-cosine to rest over `duration_s`, then rest (Table 9.4).
    pub fn disengage(omega_max_rad_s: f64, start_s: f64, duration_s: f64, psi0_rad: f64) -> Self {
        Self::manoeuvre(
            Phase::Disengage,
            omega_max_rad_s,
            start_s,
            duration_s,
            psi0_rad,
        )
    }

    fn manoeuvre(
        phase: Phase,
        omega_max: f64,
        start_s: f64,
        duration_s: f64,
        psi0_rad: f64,
    ) -> Self {
        let (from, delta) = match phase {
            Phase::Engage => (0.0, omega_max),
            Phase::Disengage => (omega_max, -omega_max),
        };
        let mut s = Self::from_pieces(
            &[
                (start_s, from, 0.0, Shape::Linear),
                (duration_s, from, delta, Shape::HalfCosine),
                (0.0, from + delta, 0.0, Shape::Linear),
            ],
            psi0_rad,
            RotationSense::default(),
        );
        s.manoeuvre = Some(Manoeuvre {
            phase,
            start_s,
            duration_s,
            omega_max_rad_s: omega_max,
        });
        s
    }

    /// The Froude rig sequence of App. E.3: rest until `start_s`, Eq. E.3 half-cosine to
    /// `omega_hold_rad_s` over `engage_s`, hold for `hold_s`, Eq. E.4 linear spin-down over
    /// `disengage_s`, rest. Ω̇ jumps at the start and end of the spin-down, as in the rig.
    pub fn froude_rig(
        omega_hold_rad_s: f64,
        start_s: f64,
        engage_s: f64,
        hold_s: f64,
        disengage_s: f64,
        psi0_rad: f64,
    ) -> Self {
        let w = omega_hold_rad_s;
        Self::from_pieces(
            &[
                (start_s, 0.0, 0.0, Shape::Linear),
                (engage_s, 0.0, w, Shape::HalfCosine),
                (hold_s, w, 0.0, Shape::Linear),
                (disengage_s, w, -w, Shape::Linear),
                (0.0, 0.0, 0.0, Shape::Linear),
            ],
            psi0_rad,
            RotationSense::default(),
        )
    }

    /// Ω fixed for all time.
    pub fn constant(omega_rad_s: f64, psi0_rad: f64) -> Self {
        Self::from_pieces(
            &[(0.0, omega_rad_s, 0.0, Shape::Linear)],
            psi0_rad,
            RotationSense::default(),
        )
    }

    /// Ω through the points (tᵢ, Ωᵢ), joined linearly, held before the first and after the last.
    /// Times must start at ≥ 0 and increase (checked by the spec's validation).
    pub fn table(time_s: &[f64], omega_rad_s: &[f64], psi0_rad: f64) -> Self {
        let mut pieces = vec![(time_s[0], omega_rad_s[0], 0.0, Shape::Linear)];
        for i in 1..time_s.len() {
            pieces.push((
                time_s[i] - time_s[i - 1],
                omega_rad_s[i - 1],
                omega_rad_s[i] - omega_rad_s[i - 1],
                Shape::Linear,
            ));
        }
        pieces.push((0.0, omega_rad_s[omega_rad_s.len() - 1], 0.0, Shape::Linear));
        Self::from_pieces(&pieces, psi0_rad, RotationSense::default())
    }

    /// The same schedule with another sense of rotation.
    pub fn with_rotation(mut self, rotation: RotationSense) -> Self {
        self.rotation = rotation;
        self
    }

    /// Ω, Ω̇ and ψ at time `t_s`.
    pub fn at(&self, t_s: f64) -> HubState {
        // Segments are few (≤ 5) except for user tables, so a partition point is enough.
        let i = self
            .segments
            .partition_point(|s| s.t0_s <= t_s)
            .saturating_sub(1);
        self.segments[i].at(t_s)
    }

    /// The segment table (for packing into GPU buffers).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The half-cosine manoeuvre, for `engage` and `disengage` profiles.
    pub fn manoeuvre_info(&self) -> Option<Manoeuvre> {
        self.manoeuvre
    }

    pub fn rotation(&self) -> RotationSense {
        self.rotation
    }
}

/// IATR maximum hub speed, Table 9.4: 28.650 rev/s = 180.01 rad/s.
pub const IATR_OMEGA_MAX_RAD_S: f64 = 28.650 * 2.0 * PI;
/// The fastest hub speed an input may ask for: 10⁴ rad/s (95 000 rpm), far past any rotor, so
/// that the Ω²-scaled loads stay finite.
pub const MAX_HUB_SPEED_RAD_S: f64 = 1.0e4;
/// IATR manoeuvre start, s: 3 s of airwake immersion before the manoeuvre (§9.3).
pub const IATR_START_S: f64 = 3.0;
/// IATR engagement/disengagement time, Table 9.4: 10/3 s.
pub const IATR_DURATION_S: f64 = 10.0 / 3.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_azimuth_is_continuous_across_segments() {
        let s = SpeedSchedule::froude_rig(22.0, 6.0, 8.0, 30.0, 8.0, 0.3);
        for seg in s.segments().windows(2) {
            let t = seg[1].t0_s;
            let before = seg[0].at(t).psi_rad;
            assert!(
                (before - seg[1].psi0_rad).abs() < 1e-12,
                "{before} vs {}",
                seg[1].psi0_rad
            );
        }
        assert_eq!(s.at(0.0).psi_rad, 0.3);
    }
}
