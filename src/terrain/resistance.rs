//! Granular resistance: what the bed does to the plates. Two models, each where it is valid:
//!
//! - **Cutting face: the Fundamental Earthmoving Equation** (Reece 1964, McKyes 1985 N-factors;
//!   the form of Wagner, arXiv 2505.19330 \[src\]). Per edge sample of width w at
//!   cutting depth d (the bed just ahead of the edge minus the edge height):
//!   `F = w (γ d² N_γ + c d N_c + q d N_q)`, γ = ρ g, c = cohesion, q = surcharge of the heap
//!   ahead; β (the failure plane) minimises N_γ (passive failure). F acts at δ to the blade
//!   normal: on the tool `F (−cos δ ẑ_s − sin δ x̂_s)` (the chip pushes the blade back and down
//!   and drags it along its face). The wedge is a horizontal-cutting model: it acts on the
//!   edge's horizontal advance along the scoop's axis, scaled by that advance's share of the
//!   edge's travel (a closing rotation mostly lifts the edge; lifting the overburden is left to
//!   the RFT elements). The wedge fails quasi-statically under the edge's path, so that share
//!   and the no-positive-work projection use the motion averaged over the last height-map cell
//!   of travel, not one control tick's velocity with the arm's tick-scale wobble in it. The rake angle α is the bottom plate's angle to horizontal, clamped to
//!   [20°, 90°]: below 20° the planar wedge grows without bound (N_γ ∝ cot α) and would no
//!   longer fit in front of a 15 cm scoop \[est\]. Adhesion c_a and the inertial term
//!   are left out (c_a ≈ 0 for dry media; ρv²wd is < 1 % at 4 cm/s).
//! - **Every other submerged face: resistive force theory** (Li, Zhang, Goldman, Science 2013;
//!   generic coefficients [src, as in `qishuny/3D-RFT-wheel`]). An element of area
//!   A at depth |z| below the local bed, moving with velocity v into the bed (outer face leading),
//!   feels `ζ |z| A_p (−α_x ê + α_z ẑ)`: ê is the horizontal direction of motion, γ the angle of
//!   v below horizontal, β the plate's angle in the (ê, ẑ) plane (positive when it rises toward
//!   the motion), A_p the area projected into that plane (the 3-D extension by projection \[est\]).
//!   This is the bearing under the back when it swings down, the sides pushed sideways by
//!   swivel, and any plunge of a plate into uncut bed.
//!
//! The split avoids counting the cut twice: the edge lowers the height map where it passes, so
//! the bottom plate behind it lies in its own trench and the FEE carries the cutting force.
//! Sliding faces also feel wall friction `tan δ · K₀ γ |z|` (Jaky K₀ = 1 − sin φ, at-rest earth
//! pressure \[recall\]) — the side-wall term that Balovnev's side-plate row stands for [src
//! `nasa/ow_simulator`]. Every resistive force is regularised below 1 mm/s (the smooth contact of
//! Dyad's `SoilContact`, `tanh(v/v_t)` [src help.juliahub.com], here a linear ramp) and projected
//! so it never does positive work: granular resistance only dissipates.

use crate::terrain::spec::{Material, Model};
use nalgebra::Vector3;

pub const GRAVITY: f64 = 9.81;
/// Below this speed (m/s) resistance ramps linearly to zero (a kinematic tool at rest feels none).
pub const REGULARISATION_SPEED: f64 = 1e-3;

/// Generic RFT coefficients (dimensionless shares of ζ), Li, Zhang & Goldman, Science 2013.
mod generic {
    pub(super) const A00: f64 = 0.206;
    pub(super) const A10: f64 = 0.169;
    pub(super) const B11: f64 = 0.212;
    pub(super) const B01: f64 = 0.358;
    pub(super) const BM11: f64 = 0.055;
    pub(super) const C11: f64 = -0.124;
    pub(super) const C01: f64 = 0.253;
    pub(super) const CM11: f64 = 0.007;
    pub(super) const D10: f64 = 0.088;
}

/// RFT stress shares (α_x, α_z) for plate angle β and intrusion angle γ, given as sines and
/// cosines so the inner loop needs no trigonometry. α_x resists the horizontal motion, α_z acts
/// upward; multiply by ζ|z|.
#[inline]
pub fn rft_shares(sin_beta: f64, cos_beta: f64, sin_gamma: f64, cos_gamma: f64) -> (f64, f64) {
    use generic::*;
    let sin_2b = 2.0 * sin_beta * cos_beta;
    let cos_2b = cos_beta * cos_beta - sin_beta * sin_beta;
    let sin_2b_plus_g = sin_2b * cos_gamma + cos_2b * sin_gamma;
    let sin_minus_2b_plus_g = -sin_2b * cos_gamma + cos_2b * sin_gamma;
    let cos_2b_plus_g = cos_2b * cos_gamma - sin_2b * sin_gamma;
    let cos_minus_2b_plus_g = cos_2b * cos_gamma + sin_2b * sin_gamma;
    let alpha_z = A00 + A10 * cos_2b + B11 * sin_2b_plus_g + B01 * sin_gamma + BM11 * sin_minus_2b_plus_g;
    let alpha_x = C11 * cos_2b_plus_g + C01 * cos_gamma + CM11 * cos_minus_2b_plus_g + D10 * sin_2b;
    (alpha_x, alpha_z)
}

/// Removes any component of `force` that would do positive work along `velocity`.
#[inline]
pub fn dissipative(force: Vector3<f64>, velocity: &Vector3<f64>) -> Vector3<f64> {
    let power = force.dot(velocity);
    let speed2 = velocity.norm_squared();
    if power > 0.0 && speed2 > 0.0 {
        force - velocity * (power / speed2)
    } else {
        force
    }
}

/// Per-material constants of the element model.
#[derive(Debug, Clone, Copy)]
pub struct BedResistance {
    /// ζ of the loose (critical-state) medium (N/m³).
    pub loose_zeta: f64,
    /// Dense / loose strength per unit relative density: ζ(D_r) = ζ_loose (1 + dilatancy D_r).
    pub dilatancy: f64,
    /// tan δ · K₀ · γ (N/m³): wall-friction stress per metre of depth.
    pub wall_friction_gradient: f64,
}

/// The lead weight reaches 1 when the motion enters the face at this sine of the angle (10°):
/// a plate moving edge-on feels no RFT stress, one entering the bed at 10° or more the whole.
pub const LEAD_SINE: f64 = 0.173_648_177_666_930_35;

/// How much of the RFT stress a face gets: 0 trailing or edge-on, 1 leading by `LEAD_SINE` or
/// more, a smoothstep between — so a face turning through edge-on changes its force smoothly
/// instead of switching it on in one tick.
#[inline]
pub fn lead_weight(entry_sine: f64) -> f64 {
    let x = (entry_sine / LEAD_SINE).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl BedResistance {
    pub fn new(material: &Material, model: &Model) -> Self {
        let unit_weight = material.density * GRAVITY;
        let at_rest = 1.0 - material.friction.sin();
        Self {
            loose_zeta: model.loose_zeta(material),
            dilatancy: model.dilatancy.max(0.0),
            wall_friction_gradient: material.wall_friction.tan() * at_rest * unit_weight,
        }
    }

    /// ζ at relative density `packing`.
    #[inline]
    pub fn zeta(&self, packing: f64) -> f64 {
        self.loose_zeta * (1.0 + self.dilatancy * packing)
    }

    /// RFT force (world, N) on one element of `area` (m²) with outward unit normal `outward`, at
    /// `depth` (m, > 0 below the bed) and moving along `direction` (the element's path
    /// direction, any length), in a medium of RFT scale `zeta`. Zero for a trailing face; the
    /// lead weight smooths the edge-on transition.
    #[inline]
    pub fn element_force(
        &self,
        outward: &Vector3<f64>,
        direction: &Vector3<f64>,
        depth: f64,
        area: f64,
        zeta: f64,
    ) -> Vector3<f64> {
        let speed = direction.norm();
        if !(depth > 0.0) || !(speed > 1e-12) {
            return Vector3::zeros();
        }
        let weight = lead_weight(direction.dot(outward) / speed);
        if !(weight > 0.0) {
            return Vector3::zeros();
        }
        // The (ê, ẑ) plane of motion.
        let horizontal = (direction.x * direction.x + direction.y * direction.y).sqrt();
        let (ex, ey) = if horizontal > 1e-3 * speed {
            (direction.x / horizontal, direction.y / horizontal)
        } else {
            let nh = (outward.x * outward.x + outward.y * outward.y).sqrt();
            if nh > 1e-9 {
                (outward.x / nh, outward.y / nh)
            } else {
                (1.0, 0.0)
            }
        };
        let cos_gamma = (direction.x * ex + direction.y * ey) / speed;
        let sin_gamma = -direction.z / speed;
        let normal_e = outward.x * ex + outward.y * ey;
        let normal_z = outward.z;
        let in_plane = (normal_e * normal_e + normal_z * normal_z).sqrt();
        if !(in_plane > 1e-9) {
            return Vector3::zeros();
        }
        // The plate's downward-facing normal is (sin β, −cos β) in (ê, ẑ).
        let sign = if normal_z > 0.0 { -1.0 } else { 1.0 };
        let sin_beta = sign * normal_e / in_plane;
        let cos_beta = -sign * normal_z / in_plane;
        let (alpha_x, alpha_z) = rft_shares(sin_beta, cos_beta, sin_gamma, cos_gamma);
        let stress = zeta * depth * area * in_plane * weight;
        dissipative(
            Vector3::new(-alpha_x * ex, -alpha_x * ey, alpha_z) * stress,
            direction,
        )
    }

    /// Normal pressure (Pa) a sliding face feels at `depth`: K₀ γ |z| — times tan δ, the
    /// wall-friction stress.
    #[inline]
    pub fn wall_friction_stress(&self, depth: f64) -> f64 {
        if depth > 0.0 {
            self.wall_friction_gradient * depth
        } else {
            0.0
        }
    }
}

/// McKyes N-factors at one rake angle, with the failure-plane angle that minimises N_γ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthmovingFactors {
    pub n_gamma: f64,
    pub n_cohesion: f64,
    pub n_surcharge: f64,
    /// β* (rad).
    pub failure_angle: f64,
    /// cot β*.
    pub cot_failure: f64,
}

impl EarthmovingFactors {
    /// N-factors for rake `alpha`, internal friction `phi`, wall friction `delta` (rad), β*
    /// found on a 0.1° grid over (0, 90°). `None` when no failure plane gives a positive wedge.
    pub fn solve(alpha: f64, phi: f64, delta: f64) -> Option<Self> {
        Self::solve_on(&FailurePlanes::new(phi), alpha, delta)
    }

    /// As [`EarthmovingFactors::solve`], on failure planes tabulated for the material's φ.
    fn solve_on(planes: &FailurePlanes, alpha: f64, delta: f64) -> Option<Self> {
        let cot_alpha = cot(alpha);
        let (sin_ad, cos_ad) = (alpha + delta).sin_cos();
        let mut best: Option<Self> = None;
        for ((&beta, &cot_beta), &cot_beta_phi) in
            planes.beta.iter().zip(&planes.cot_beta).zip(&planes.cot_beta_phi)
        {
            let d = cos_ad + sin_ad * cot_beta_phi;
            if !(d > 1e-9) {
                continue;
            }
            let n_gamma = (cot_alpha + cot_beta) / (2.0 * d);
            if n_gamma > 0.0 && best.is_none_or(|b| n_gamma < b.n_gamma) {
                best = Some(Self {
                    n_gamma,
                    n_cohesion: (1.0 + cot_beta * cot_beta_phi) / d,
                    n_surcharge: 2.0 * n_gamma,
                    failure_angle: beta,
                    cot_failure: cot_beta,
                });
            }
        }
        best
    }
}

fn cot(x: f64) -> f64 {
    x.cos() / x.sin()
}

/// Failure planes searched for β*: 0.1° … 89.9°.
const FAILURE_PLANES: usize = 899;

/// The candidate failure planes β with cot β and cot(β + φ): they depend on the material only,
/// so the table's 71 rake angles share one set of trigonometry.
struct FailurePlanes {
    beta: [f64; FAILURE_PLANES],
    cot_beta: [f64; FAILURE_PLANES],
    cot_beta_phi: [f64; FAILURE_PLANES],
}

impl FailurePlanes {
    fn new(phi: f64) -> Self {
        let mut planes = Self {
            beta: [0.0; FAILURE_PLANES],
            cot_beta: [0.0; FAILURE_PLANES],
            cot_beta_phi: [0.0; FAILURE_PLANES],
        };
        for i in 0..FAILURE_PLANES {
            let beta = ((i + 1) as f64 * 0.1).to_radians();
            planes.beta[i] = beta;
            planes.cot_beta[i] = cot(beta);
            planes.cot_beta_phi[i] = cot(beta + phi);
        }
        planes
    }
}

/// Smallest and largest rake angle the cutting model is evaluated at (rad): the wedge analysis
/// is for forward-raked blades.
pub const MIN_RAKE: f64 = 20.0 * std::f64::consts::PI / 180.0;
pub const MAX_RAKE: f64 = std::f64::consts::FRAC_PI_2;
const TABLE_STEP_DEG: f64 = 1.0;
const TABLE_LEN: usize = 71; // 20° ..= 90°

/// N-factors tabulated over the rake angle once per material (the β* search is too slow for the
/// loop), linearly interpolated.
#[derive(Debug, Clone)]
pub struct EarthmovingTable {
    factors: [EarthmovingFactors; TABLE_LEN],
}

impl EarthmovingTable {
    pub fn new(material: &Material) -> Self {
        let fallback = EarthmovingFactors {
            n_gamma: 0.0,
            n_cohesion: 0.0,
            n_surcharge: 0.0,
            failure_angle: 0.0,
            cot_failure: 0.0,
        };
        let planes = FailurePlanes::new(material.friction);
        let mut factors = [fallback; TABLE_LEN];
        for (k, slot) in factors.iter_mut().enumerate() {
            let alpha = MIN_RAKE + (k as f64 * TABLE_STEP_DEG).to_radians();
            *slot = EarthmovingFactors::solve_on(&planes, alpha, material.wall_friction).unwrap_or(fallback);
        }
        Self { factors }
    }

    /// Factors at rake `alpha` (rad), clamped to [`MIN_RAKE`], [`MAX_RAKE`].
    pub fn at(&self, alpha: f64) -> EarthmovingFactors {
        let position = ((alpha.clamp(MIN_RAKE, MAX_RAKE) - MIN_RAKE).to_degrees() / TABLE_STEP_DEG)
            .clamp(0.0, (TABLE_LEN - 1) as f64);
        let k = (position as usize).min(TABLE_LEN - 2);
        let t = position - k as f64;
        let (a, b) = (self.factors[k], self.factors[k + 1]);
        let mix = |x: f64, y: f64| x + (y - x) * t;
        EarthmovingFactors {
            n_gamma: mix(a.n_gamma, b.n_gamma),
            n_cohesion: mix(a.n_cohesion, b.n_cohesion),
            n_surcharge: mix(a.n_surcharge, b.n_surcharge),
            failure_angle: mix(a.failure_angle, b.failure_angle),
            cot_failure: mix(a.cot_failure, b.cot_failure),
        }
    }
}

/// FEE cutting force magnitude (N) for width `width`, depth `depth` (m), unit weight γ (N/m³),
/// cohesion (Pa) and surcharge (Pa).
#[inline]
pub fn cutting_force(
    factors: &EarthmovingFactors,
    width: f64,
    depth: f64,
    unit_weight: f64,
    cohesion: f64,
    surcharge: f64,
) -> f64 {
    if !(depth > 0.0) {
        return 0.0;
    }
    width
        * (unit_weight * depth * depth * factors.n_gamma
            + (cohesion * factors.n_cohesion + surcharge * factors.n_surcharge) * depth)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::test_support::{granular, sand};
    use std::f64::consts::FRAC_PI_2;

    /// A worked check of the FEE: w 0.10 m, d 0.05 m, α 45°, loose sand ρ 1500 kg/m³,
    /// φ 32°, δ 20° → β* ≈ 33°, N_γ ≈ 1.50, F ≈ 5.5 N (F_h 5.0, F_v 2.3).
    #[test]
    fn fee_reproduces_the_worked_check() {
        let (phi, delta) = (32f64.to_radians(), 20f64.to_radians());
        let f = EarthmovingFactors::solve(45f64.to_radians(), phi, delta).expect("wedge");
        assert!((f.failure_angle.to_degrees() - 33.0).abs() < 1.0, "{f:?}");
        assert!((f.n_gamma - 1.50).abs() < 0.02, "{f:?}");
        let force = cutting_force(&f, 0.10, 0.05, 1500.0 * GRAVITY, 0.0, 0.0);
        assert!((force - 5.5).abs() < 0.1, "{force}");
        let horizontal = force * (45f64 + 20.0).to_radians().sin();
        let vertical = force * (45f64 + 20.0).to_radians().cos();
        assert!((horizontal - 5.0).abs() < 0.1 && (vertical - 2.3).abs() < 0.1);
        // Crushed slate (φ 42°, δ 28°) → N_γ ≈ 2.25, F ≈ 8.3 N.
        let slate = EarthmovingFactors::solve(45f64.to_radians(), 42f64.to_radians(), 28f64.to_radians())
            .expect("wedge");
        let f_slate = cutting_force(&slate, 0.10, 0.05, 1500.0 * GRAVITY, 0.0, 0.0);
        assert!((f_slate - 8.3).abs() < 0.2, "{f_slate}");
    }

    /// A smooth vertical blade (α 90°, δ 0) is Rankine's passive wall: the wedge's critical plane
    /// lies at 45° − φ/2 and the factors are K_p/2, 2√K_p and K_p, K_p = tan²(45° + φ/2) — for
    /// φ = 30°, β* 30°, N_γ 1.5, N_c 2√3, N_q 3.
    #[test]
    fn a_smooth_vertical_blade_meets_rankines_passive_pressure() {
        let phi = 30f64.to_radians();
        let f = EarthmovingFactors::solve(FRAC_PI_2, phi, 0.0).expect("wedge");
        let k_p = (std::f64::consts::FRAC_PI_4 + phi / 2.0).tan().powi(2);
        assert!((k_p - 3.0).abs() < 1e-12);
        assert!((f.failure_angle.to_degrees() - 30.0).abs() < 1e-9, "{f:?}");
        assert!((f.cot_failure - 3f64.sqrt()).abs() < 1e-9, "{f:?}");
        assert!((f.n_gamma - k_p / 2.0).abs() < 1e-9, "{f:?}");
        assert!((f.n_cohesion - 2.0 * k_p.sqrt()).abs() < 1e-9, "{f:?}");
        assert!((f.n_surcharge - k_p).abs() < 1e-9, "{f:?}");
    }

    /// The table interpolates the direct solution.
    #[test]
    fn table_matches_direct_solution() {
        let material = sand();
        let table = EarthmovingTable::new(&material);
        let alpha = 37.5f64.to_radians();
        let direct =
            EarthmovingFactors::solve(alpha, material.friction, material.wall_friction).expect("wedge");
        assert!((table.at(alpha).n_gamma - direct.n_gamma).abs() < 0.01 * direct.n_gamma);
        assert_eq!(table.at(-1.0), table.at(MIN_RAKE), "rake is clamped");
    }

    /// Cohesion and surcharge add the c·d·N_c and q·d·N_q terms; deeper cuts take more force.
    #[test]
    fn cohesion_surcharge_and_depth_raise_the_cutting_force() {
        let f = EarthmovingFactors::solve(30f64.to_radians(), 0.6, 0.4).expect("wedge");
        let base = cutting_force(&f, 0.1, 0.05, 15000.0, 0.0, 0.0);
        let sticky = cutting_force(&f, 0.1, 0.05, 15000.0, 1000.0, 0.0);
        let loaded = cutting_force(&f, 0.1, 0.05, 15000.0, 0.0, 500.0);
        assert!((sticky - base - 0.1 * 1000.0 * 0.05 * f.n_cohesion).abs() < 1e-9);
        assert!((loaded - base - 0.1 * 500.0 * 0.05 * f.n_surcharge).abs() < 1e-9);
        assert!(cutting_force(&f, 0.1, 0.07, 15000.0, 0.0, 0.0) > base);
        assert_eq!(cutting_force(&f, 0.1, 0.0, 15000.0, 0.0, 0.0), 0.0);
    }

    /// The generic set gives α_z(β = 0, γ = π/2) = 1: ζ is the pressure gradient under a
    /// horizontal plate pushed straight down, and such a plate feels no sideways force.
    #[test]
    fn rft_generic_vertical_intrusion_is_unit() {
        let (ax, az) = rft_shares(0.0, 1.0, FRAC_PI_2.sin(), FRAC_PI_2.cos());
        assert!((az - 1.0).abs() < 1e-12 && ax.abs() < 1e-12);
        let bed = BedResistance::new(&sand(), &granular());
        let zeta = bed.zeta(0.0);
        let force = bed.element_force(&-Vector3::z(), &Vector3::new(0.0, 0.0, -0.01), 0.05, 1e-3, zeta);
        assert!((force.z - zeta * 0.05 * 1e-3).abs() < 1e-9, "{force}");
        assert!(force.x.abs() < 1e-12 && force.y.abs() < 1e-12);
    }

    /// No bed, no force: an element above the surface (depth ≤ 0) or at rest feels nothing.
    #[test]
    fn no_force_above_the_surface_or_at_rest() {
        let bed = BedResistance::new(&sand(), &granular());
        let v = Vector3::new(0.02, 0.0, -0.01);
        let z = bed.zeta(0.0);
        assert_eq!(
            bed.element_force(&-Vector3::z(), &v, -0.01, 1e-3, z),
            Vector3::zeros()
        );
        assert_eq!(
            bed.element_force(&-Vector3::z(), &v, 0.0, 1e-3, z),
            Vector3::zeros()
        );
        assert_eq!(
            bed.element_force(&-Vector3::z(), &Vector3::zeros(), 0.05, 1e-3, z),
            Vector3::zeros()
        );
    }

    /// Resistance opposes motion (power f·v ≤ 0) for every orientation and direction, and grows
    /// linearly with depth and with ζ.
    #[test]
    fn rft_element_force_dissipates_and_grows_with_depth() {
        let bed = BedResistance::new(&sand(), &granular());
        let mut rng = fastrand::Rng::with_seed(3);
        let unit = |rng: &mut fastrand::Rng| {
            Vector3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5).normalize()
        };
        let z = bed.zeta(0.0);
        for _ in 0..2000 {
            let n = unit(&mut rng);
            let v = unit(&mut rng) * 0.03;
            let shallow = bed.element_force(&n, &v, 0.02, 1e-3, z);
            let deep = bed.element_force(&n, &v, 0.04, 1e-3, z);
            let dense = bed.element_force(&n, &v, 0.02, 1e-3, 2.0 * z);
            assert!(shallow.dot(&v) <= 1e-15, "{n} {v} {shallow}");
            assert!((deep - shallow * 2.0).norm() < 1e-9);
            assert!((dense - shallow * 2.0).norm() < 1e-9);
        }
    }

    /// A vertical plate dragged sideways through sand (β = 90°, γ = 0) meets the RFT's
    /// α_x = 0.37 ζ|z| against the motion.
    #[test]
    fn vertical_plate_dragged_horizontally() {
        let bed = BedResistance::new(&sand(), &granular());
        let z = bed.zeta(0.0);
        let force = bed.element_force(&Vector3::x(), &Vector3::new(0.02, 0.0, 0.0), 0.05, 1e-3, z);
        let expected = 0.37 * z * 0.05 * 1e-3;
        assert!((force.x + expected).abs() < 1e-6 * expected.max(1.0), "{force}");
    }

    /// A face gets no RFT stress edge-on or trailing, all of it entering at 10° or more, and a
    /// smooth ramp between: turning a plate through edge-on changes its force continuously.
    #[test]
    fn the_lead_weight_ramps_smoothly_through_edge_on() {
        assert_eq!(lead_weight(-0.3), 0.0);
        assert_eq!(lead_weight(0.0), 0.0);
        assert_eq!(lead_weight(LEAD_SINE), 1.0);
        assert_eq!(lead_weight(0.9), 1.0);
        assert!((lead_weight(0.5 * LEAD_SINE) - 0.5).abs() < 1e-12);
        let mut previous = 0.0;
        for k in 1..=1000 {
            let w = lead_weight(k as f64 * LEAD_SINE / 1000.0);
            assert!(
                w >= previous && w - previous < 0.002,
                "step {k}: {previous} → {w}"
            );
            previous = w;
        }
    }

    /// Dense bed is stronger than loose by (1 + dilatancy · D_r); a measured ζ is used as is,
    /// otherwise it follows 3D-RFT's ξ_n(μ): ρ g (894 μ³ − 386 μ² + 89 μ) × 0.876 × rft_scale.
    #[test]
    fn zeta_follows_packing_and_the_3d_rft_scaling() {
        let model = granular();
        let bed = BedResistance::new(&sand(), &model);
        assert_eq!(bed.zeta(0.0), 1.7e5);
        assert!((bed.zeta(0.5) - 1.7e5 * (1.0 + 0.5 * model.dilatancy)).abs() < 1e-6);
        let derived = Material {
            penetration: None,
            ..sand()
        };
        let mu = 32f64.to_radians().tan();
        let xi = 1500.0 * GRAVITY * (894.0 * mu.powi(3) - 386.0 * mu * mu + 89.0 * mu);
        let expected = model.rft_scale * 0.87574 * xi;
        assert!((model.loose_zeta(&derived) - expected).abs() < 1e-6 * expected);
    }
}
