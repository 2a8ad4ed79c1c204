//! Force chains in coarse media (SPEC §6: "force chains build with monotone penetration and are
//! broken by reversing shear"). When grains are not much smaller than the tool, drag is stick-slip:
//! jammed states form and collapse, a saw-tooth force (Albert et al., PRE 64 031307 and PRL 84
//! 5122 \[src\]; a stochastic release model reproduces it, PRE 64 051303 \[src\]). A
//! phenomenological recipe \[est\] is implemented directly:
//!
//! - **Build**: while the edge is in the bed and advances along the scoop's horizontal cutting
//!   direction ĉ, the chain force grows by `stiffness` per metre of advance; retreat unloads it
//!   elastically at the same stiffness; out of the bed there is no chain.
//! - **Release**: when the chain force exceeds `strength × F_qs(d) × ξ` — F_qs the quasi-static
//!   FEE cutting force at the current depth, ξ lognormal with mean 1 and coefficient of variation
//!   `scatter`, drawn anew after each release — it drops by a share drawn uniformly around `drop`
//!   (as wide as fits in [0, 1]).
//! - **Reversing shear** breaks chains: two shear channels track the lateral sweep of the scoop
//!   body (yaw increments × L/2 plus the edge's lateral translation: swivel) and the roll sweep of
//!   its sides (roll increments about x̂ × W/2: twist). When a channel's direction reverses, the
//!   chain force present decays linearly with the reversed travel and is gone after `reversal`
//!   metres; the new direction then counts as monotone until it reverses again.
//!
//! Calibration: vibratory tillage reduces draft when the velocity ratio λ = 2πfA/v exceeds 1
//! \[recall\], by 29–34 % (subsoiler, Karoonboonyanan et al. \[src\]) to > 60 % (A = 50 mm, 3.4 Hz
//! \[src\]). In this model a reversal erases the chain, so the mean chain force under oscillation
//! is that of chains built over the advance made between reversals; a swivel with λ > 1 sweeps
//! more than `reversal` each half period, which is the regime where the literature reports the
//! large reductions. `reversal` is a few grain diameters \[est\]; it is a terrain parameter, not
//! tuned to any routine's outcome.

use crate::terrain::spec::Jamming;
use nalgebra::Vector3;

/// Displacements smaller than this (m) neither reverse nor break a channel (numerical noise).
const SHEAR_NOISE: f64 = 1e-9;

/// One direction of shear and how far it has travelled since it last reversed.
#[derive(Debug, Clone, Copy, Default)]
struct ShearChannel {
    /// +1 / −1: the current direction; 0 before any motion.
    direction: i8,
    /// Reversed travel since the last reversal (m); `None` once the chains are fully broken.
    reversed: Option<f64>,
}

impl ShearChannel {
    /// Feeds one step's signed shear displacement; returns the share (0..=1) of the chain force
    /// that this step breaks.
    fn advance(&mut self, displacement: f64, reversal: f64) -> f64 {
        if displacement.abs() < SHEAR_NOISE || !displacement.is_finite() {
            return 0.0;
        }
        let direction = if displacement > 0.0 { 1 } else { -1 };
        if self.direction == 0 {
            self.direction = direction;
            return 0.0;
        }
        if direction != self.direction {
            self.direction = direction;
            self.reversed = Some(0.0);
        }
        let Some(travelled) = self.reversed else {
            return 0.0;
        };
        let remaining = reversal - travelled;
        let step = displacement.abs();
        if step >= remaining {
            self.reversed = None;
            1.0
        } else {
            self.reversed = Some(travelled + step);
            step / remaining
        }
    }
}

/// What the chains need to know about one step.
#[derive(Debug, Clone, Copy)]
pub struct ChainInput {
    /// Whether the cutting edge is in the bed.
    pub in_bed: bool,
    /// Signed advance of the edge along the cutting direction this step (m).
    pub advance: f64,
    /// Lateral (yaw) and roll shear displacements this step (m).
    pub lateral_shear: f64,
    pub roll_shear: f64,
    /// Quasi-static cutting force at the current depth (N).
    pub quasi_static: f64,
}

/// The chain state of one scoop in one terrain.
#[derive(Debug, Clone)]
pub struct ForceChains {
    params: Jamming,
    /// Current chain force (N), ≥ 0.
    force: f64,
    /// ξ of the current chain.
    threshold_factor: f64,
    lateral: ShearChannel,
    roll: ShearChannel,
    /// The direction the chain pushes on the tool (world, unit): against the cut.
    direction: Vector3<f64>,
    releases: u64,
}

impl ForceChains {
    pub fn new(params: Jamming, rng: &mut fastrand::Rng) -> Self {
        let mut chains = Self {
            params,
            force: 0.0,
            threshold_factor: 1.0,
            lateral: ShearChannel::default(),
            roll: ShearChannel::default(),
            direction: Vector3::zeros(),
            releases: 0,
        };
        chains.threshold_factor = chains.draw_threshold(rng);
        chains
    }

    /// ξ: lognormal with mean 1 and coefficient of variation `scatter`.
    fn draw_threshold(&self, rng: &mut fastrand::Rng) -> f64 {
        let cv = self.params.scatter.max(0.0);
        let sigma2 = (1.0 + cv * cv).ln();
        let normal = standard_normal(rng);
        (-0.5 * sigma2 + sigma2.sqrt() * normal).exp()
    }

    /// One step; `cut_direction` is the horizontal unit vector the scoop cuts along.
    pub fn step(&mut self, input: &ChainInput, cut_direction: &Vector3<f64>, rng: &mut fastrand::Rng) {
        if !input.in_bed {
            self.force = 0.0;
            return;
        }
        self.direction = -cut_direction;
        let reversal = self.params.reversal.max(SHEAR_NOISE);
        let broken_lateral = self.lateral.advance(input.lateral_shear, reversal);
        let broken_roll = self.roll.advance(input.roll_shear, reversal);
        self.force *= (1.0 - broken_lateral) * (1.0 - broken_roll);
        if input.advance.is_finite() {
            self.force = (self.force + self.params.stiffness * input.advance).max(0.0);
        }
        let threshold = self.params.strength * input.quasi_static.max(0.0) * self.threshold_factor;
        if self.force > threshold {
            let mean = self.params.drop.clamp(0.0, 1.0);
            let half_width = mean.min(1.0 - mean);
            let share = (mean + half_width * (2.0 * rng.f64() - 1.0)).clamp(0.0, 1.0);
            // A release at zero threshold (no depth) empties the chain.
            self.force = if threshold > 0.0 {
                self.force * (1.0 - share)
            } else {
                0.0
            };
            self.threshold_factor = self.draw_threshold(rng);
            self.releases += 1;
        }
    }

    /// The chain's force on the tool (world, N).
    pub fn force(&self) -> Vector3<f64> {
        self.direction * self.force
    }

    /// The chain force's magnitude (N).
    pub fn magnitude(&self) -> f64 {
        self.force
    }

    /// How many times the chains have given way.
    pub fn releases(&self) -> u64 {
        self.releases
    }
}

/// A standard normal deviate (Box–Muller; only drawn at releases, off the common path).
fn standard_normal(rng: &mut fastrand::Rng) -> f64 {
    let u = rng.f64().max(1e-300);
    let v = rng.f64();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gravel_chains() -> Jamming {
        Jamming {
            stiffness: 400.0,
            strength: 3.0,
            scatter: 0.4,
            drop: 0.6,
            reversal: 0.05,
        }
    }

    fn input(advance: f64, lateral: f64) -> ChainInput {
        ChainInput {
            in_bed: true,
            advance,
            lateral_shear: lateral,
            roll_shear: 0.0,
            quasi_static: 8.0,
        }
    }

    /// Under monotone advance the chain force builds at `stiffness` until the first release.
    #[test]
    fn chains_build_under_monotone_advance() {
        let mut rng = fastrand::Rng::with_seed(1);
        let mut chains = ForceChains::new(gravel_chains(), &mut rng);
        let mut previous = 0.0;
        for _ in 0..50 {
            chains.step(&input(1e-4, 0.0), &-Vector3::x(), &mut rng);
            if chains.releases() > 0 {
                break;
            }
            assert!((chains.magnitude() - previous - 0.04).abs() < 1e-9);
            previous = chains.magnitude();
        }
        assert!(
            chains.force().x > 0.0,
            "the chain pushes back against a cut along −x"
        );
    }

    /// Releases happen at random thresholds with mean `strength × F_qs` and CV `scatter`.
    #[test]
    fn release_thresholds_have_the_given_mean_and_scatter() {
        let mut rng = fastrand::Rng::with_seed(2);
        let chains = ForceChains::new(gravel_chains(), &mut rng);
        let samples: Vec<f64> = (0..20000).map(|_| chains.draw_threshold(&mut rng)).collect();
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        assert!((mean - 1.0).abs() < 0.02, "{mean}");
        assert!((var.sqrt() / mean - 0.4).abs() < 0.03);
    }

    /// Reversed shear breaks chains linearly: half the reversal travel leaves half the force,
    /// the full reversal travel none; continuing in the new direction breaks nothing more.
    #[test]
    fn reversing_shear_breaks_chains() {
        let mut rng = fastrand::Rng::with_seed(3);
        let mut params = gravel_chains();
        params.strength = 1e9; // no release in this test
        let mut chains = ForceChains::new(params, &mut rng);
        chains.step(&input(0.01, 0.001), &-Vector3::x(), &mut rng);
        let built = chains.magnitude();
        assert!((built - 4.0).abs() < 1e-9);
        chains.step(&input(0.0, -0.025), &-Vector3::x(), &mut rng);
        assert!((chains.magnitude() - 2.0).abs() < 1e-9, "{}", chains.magnitude());
        chains.step(&input(0.0, -0.025), &-Vector3::x(), &mut rng);
        assert!(chains.magnitude().abs() < 1e-12);
        chains.step(&input(0.01, -0.01), &-Vector3::x(), &mut rng);
        assert!(
            (chains.magnitude() - 4.0).abs() < 1e-9,
            "rebuilt and not broken again"
        );
    }

    /// Oscillating lateral shear at the same advance carries a lower mean chain force than a
    /// monotone drag.
    #[test]
    fn oscillation_lowers_the_mean_chain_force() {
        let mean_force = |amplitude: f64| {
            let mut rng = fastrand::Rng::with_seed(4);
            let mut chains = ForceChains::new(gravel_chains(), &mut rng);
            let mut sum = 0.0;
            let steps = 20000;
            for k in 0..steps {
                let t = k as f64 * 0.002;
                let lateral = amplitude * std::f64::consts::PI * (std::f64::consts::PI * t).cos() * 0.002;
                chains.step(&input(0.04 * 0.002, lateral), &-Vector3::x(), &mut rng);
                sum += chains.magnitude();
            }
            sum / steps as f64
        };
        let monotone = mean_force(0.0);
        let oscillating = mean_force(0.044);
        assert!(oscillating < 0.8 * monotone, "{oscillating} vs {monotone}");
    }

    /// Out of the bed there are no chains.
    #[test]
    fn no_chains_out_of_the_bed() {
        let mut rng = fastrand::Rng::with_seed(5);
        let mut chains = ForceChains::new(gravel_chains(), &mut rng);
        chains.step(&input(0.005, 0.0), &-Vector3::x(), &mut rng);
        assert!(chains.magnitude() > 0.0);
        let mut out = input(0.005, 0.0);
        out.in_bed = false;
        chains.step(&out, &-Vector3::x(), &mut rng);
        assert_eq!(chains.magnitude(), 0.0);
    }
}
