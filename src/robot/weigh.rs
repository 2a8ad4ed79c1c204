//! Volume by weighing, the robot's stand-in for looking into the scoop: after the lift the arm
//! rests, the controller's force readings (shifted to the scoop's TCP, the bias measured at the
//! hover pose with the scoop empty taken off) are averaged over a window, and the held mass is
//! m = −F̄_z / g. With the terrain's bulk density ρ the held volume is m / ρ — the same bank
//! volume the simulator reports — and its uncertainty is the standard error of the mean force,
//! σ_F / √n, carried through (the sensor's noise; a bias that drifts between the hover and the
//! lift is not seen by it).

use crate::terrain::resistance::GRAVITY;

/// What the readings at rest say the scoop holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weighing {
    /// Mean vertical force at the TCP, bias removed (N; negative: the load pulls down).
    pub force_z_n: f64,
    /// Standard error of that mean (N).
    pub force_z_se_n: f64,
    pub samples: usize,
}

impl Weighing {
    /// The mean and its standard error over `forces_z_n`; `None` for fewer than two readings.
    pub fn of(forces_z_n: &[f64]) -> Option<Weighing> {
        let n = forces_z_n.len();
        if n < 2 {
            return None;
        }
        let mean = forces_z_n.iter().sum::<f64>() / n as f64;
        let variance = forces_z_n.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        Some(Weighing {
            force_z_n: mean,
            force_z_se_n: (variance / n as f64).sqrt(),
            samples: n,
        })
    }

    /// The held mass (kg) and its standard error.
    pub fn mass_kg(&self) -> (f64, f64) {
        (-self.force_z_n / GRAVITY, self.force_z_se_n / GRAVITY)
    }

    /// The held bank volume (cm³) at bulk density `density_kg_m3`, and its standard error.
    pub fn volume_cm3(&self, density_kg_m3: f64) -> (f64, f64) {
        let (mass, se) = self.mass_kg();
        (mass / density_kg_m3 * 1e6, se / density_kg_m3 * 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 140 cm³ of 1,500 kg/m³ pulls down with ρ g V = 2.06 N; readings scattered ±0.5 N about it
    /// give back the volume, and the scatter's standard error shrinks as 1/√n.
    #[test]
    fn the_held_weight_gives_back_the_volume_and_its_standard_error() {
        let (density, volume_m3) = (1500.0, 140e-6);
        let weight = density * GRAVITY * volume_m3;
        let forces: Vec<f64> = (0..500)
            .map(|k| -weight + if k % 2 == 0 { 0.5 } else { -0.5 })
            .collect();
        let weighing = Weighing::of(&forces).expect("enough readings");
        let (volume, se) = weighing.volume_cm3(density);
        assert!((volume - 140.0).abs() < 1e-9, "{volume}");
        let expected_se = 0.5 * (500.0_f64 / 499.0).sqrt() / 500.0_f64.sqrt() / GRAVITY / density * 1e6;
        assert!((se - expected_se).abs() < 1e-9, "{se} vs {expected_se}");
        let (mass, _) = weighing.mass_kg();
        assert!((mass - density * volume_m3).abs() < 1e-12);
        // Two readings are the fewest with a scatter; one has none.
        assert_eq!(Weighing::of(&[1.0]), None);
        let two = Weighing::of(&[-1.0, -3.0]).expect("two readings");
        assert_eq!((two.force_z_n, two.force_z_se_n, two.samples), (-2.0, 1.0, 2));
    }
}
