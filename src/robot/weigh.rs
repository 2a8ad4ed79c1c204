//! Volume by weighing, the robot's stand-in for looking into the scoop: after the lift the arm
//! rests, the controller's force readings (shifted to the scoop's TCP, the bias measured at the
//! hover pose with the scoop empty taken off) are averaged over a window, and the held mass is
//! m = −F̄_z / g. With the terrain's bulk density ρ the held volume is m / ρ — the same bank
//! volume the simulator reports. Its standard uncertainty combines what moves the mean force:
//! the sensor's noise in the window and in the bias's readings, σ_F √(1/n + 1/n_bias), with σ_F
//! the window's scatter; and the bias's drift between the hover and the weighing, d √t, at the
//! drift rate d a setting expects of the sensor (`[weigh] drift_n_per_sqrt_s`), since no reading
//! can see it.

use crate::terrain::resistance::GRAVITY;

/// What the readings at rest say the scoop holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weighing {
    /// Mean vertical force at the TCP, bias removed (N; negative: the load pulls down).
    pub force_z_n: f64,
    /// Its standard uncertainty (N): noise in the window and the bias, and the bias's drift.
    pub force_z_uncertainty_n: f64,
    pub samples: usize,
}

/// How the bias the readings were taken against was measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasOrigin {
    /// Readings averaged for it.
    pub samples: usize,
    /// The drift expected since (N): the drift rate times √(seconds since).
    pub drift_n: f64,
}

impl Weighing {
    /// The mean over `forces_z_n` and its uncertainty against a bias measured as `bias`;
    /// `None` for fewer than two readings.
    pub fn of(forces_z_n: &[f64], bias: BiasOrigin) -> Option<Weighing> {
        let n = forces_z_n.len();
        if n < 2 {
            return None;
        }
        let mean = forces_z_n.iter().sum::<f64>() / n as f64;
        let variance = forces_z_n.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let noise = variance * (1.0 / n as f64 + 1.0 / bias.samples.max(1) as f64);
        Some(Weighing {
            force_z_n: mean,
            force_z_uncertainty_n: (noise + bias.drift_n.powi(2)).sqrt(),
            samples: n,
        })
    }

    /// The held mass (kg) and its uncertainty.
    pub fn mass_kg(&self) -> (f64, f64) {
        (-self.force_z_n / GRAVITY, self.force_z_uncertainty_n / GRAVITY)
    }

    /// The held bank volume (cm³) at bulk density `density_kg_m3`, and its uncertainty.
    pub fn volume_cm3(&self, density_kg_m3: f64) -> (f64, f64) {
        let (mass, se) = self.mass_kg();
        (mass / density_kg_m3 * 1e6, se / density_kg_m3 * 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bias of a billion readings taken just now: only the window's noise counts.
    const EXACT_BIAS: BiasOrigin = BiasOrigin {
        samples: 1_000_000_000,
        drift_n: 0.0,
    };

    /// 140 cm³ of 1,500 kg/m³ pulls down with ρ g V = 2.06 N; readings scattered ±0.5 N about it
    /// give back the volume, and against an exact bias the uncertainty is the scatter's standard
    /// error, shrinking as 1/√n.
    #[test]
    fn the_held_weight_gives_back_the_volume_and_its_standard_error() {
        let (density, volume_m3) = (1500.0, 140e-6);
        let weight = density * GRAVITY * volume_m3;
        let forces: Vec<f64> = (0..500)
            .map(|k| -weight + if k % 2 == 0 { 0.5 } else { -0.5 })
            .collect();
        let weighing = Weighing::of(&forces, EXACT_BIAS).expect("enough readings");
        let (volume, se) = weighing.volume_cm3(density);
        assert!((volume - 140.0).abs() < 1e-9, "{volume}");
        let expected_se = 0.5 * (500.0_f64 / 499.0).sqrt() / 500.0_f64.sqrt() / GRAVITY / density * 1e6;
        assert!((se - expected_se).abs() < 1e-6, "{se} vs {expected_se}");
        let (mass, _) = weighing.mass_kg();
        assert!((mass - density * volume_m3).abs() < 1e-12);
        // Two readings are the fewest with a scatter; one has none.
        assert_eq!(Weighing::of(&[1.0], EXACT_BIAS), None);
        let two = Weighing::of(&[-1.0, -3.0], EXACT_BIAS).expect("two readings");
        assert_eq!((two.force_z_n, two.samples), (-2.0, 2));
        assert!((two.force_z_uncertainty_n - 1.0).abs() < 1e-4);
    }

    /// The bias's own noise and its drift add in quadrature: with as many bias readings as
    /// window readings the noise term grows by √2, and a drift of 0.3 N on top of a 0.4 N noise
    /// term gives 0.5 N.
    #[test]
    fn the_bias_noise_and_drift_add_to_the_uncertainty() {
        let forces: Vec<f64> = (0..400).map(|k| if k % 2 == 0 { 4.0 } else { -4.0 }).collect();
        let sd = 4.0 * (400.0_f64 / 399.0).sqrt();
        let alone = Weighing::of(&forces, EXACT_BIAS)
            .expect("readings")
            .force_z_uncertainty_n;
        assert!((alone - sd / 20.0).abs() < 1e-6, "{alone}");
        let same = BiasOrigin {
            samples: 400,
            drift_n: 0.0,
        };
        let both = Weighing::of(&forces, same)
            .expect("readings")
            .force_z_uncertainty_n;
        assert!((both - alone * 2.0_f64.sqrt()).abs() < 1e-6, "{both}");
        let scaled: Vec<f64> = forces.iter().map(|f| f * 0.4 / (sd / 20.0)).collect();
        let drifting = BiasOrigin {
            samples: 1_000_000_000,
            drift_n: 0.3,
        };
        let total = Weighing::of(&scaled, drifting)
            .expect("readings")
            .force_z_uncertainty_n;
        assert!((total - 0.5).abs() < 1e-6, "{total}");
    }
}
