//! The UR5e's built-in force/torque sensor as `actual_TCP_force` reports it: base axes, torques
//! about the flange. On top of the wrench the tool feels it adds, each period:
//! - a constant zero offset ([`SENSOR_BIAS`]; the ideal model adds it too, so shovel's bias
//!   measured at rest has something to remove);
//! - white noise, σ = half the datasheet's precision (±3.5 N, ±0.2 N·m, read as 2σ of one
//!   500 Hz sample);
//! - a slow drift of that offset, a random walk (UR publishes no drift figure, only the advice to
//!   zero the sensor before use; the default, 0.02 N/√s, spreads by 0.5 N in ten minutes, well
//!   inside the ±4 N accuracy);
//! - the weight of a mass the controller's payload does not account for (the tool's true mass
//!   minus the payload set, at its centre of gravity);
//! - saturation at the sensor's range (±50 N, ±10 N·m), per axis of the sensor (flange) frame.
//!
//! The offset, noise and drift are in base axes: an offset fixed in the sensor's frame would turn
//! with the wrist, and a bias measured at the hover pose would then be wrong by up to its size
//! at another orientation — not modelled (see `docs/realistic.md`).

use crate::terrain::chains::standard_normal;
use crate::terrain::resistance::GRAVITY;
use nalgebra::{UnitQuaternion, Vector3};

/// The sensor's zero offset (N, N·m; base axes, torques about the flange) in both models.
pub const SENSOR_BIAS: [f64; 6] = [1.5, -2.0, 2.5, 0.08, -0.05, 0.03];

/// What the realistic sensor adds to the wrench; every field a setting of `shovel emulate`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSettings {
    /// Noise per axis, one standard deviation per 2 ms sample (N, N·m).
    pub noise_force_n: f64,
    pub noise_torque_nm: f64,
    /// Random-walk drift of the offset (N/√s, N·m/√s).
    pub drift_force_n_per_sqrt_s: f64,
    pub drift_torque_nm_per_sqrt_s: f64,
    /// The sensor's range per axis (N, N·m): readings saturate there.
    pub range_force_n: f64,
    pub range_torque_nm: f64,
    /// A mass on the flange the controller does not compensate (kg), at `unmodelled_cog_m`
    /// (flange frame, m): its weight is in every reading.
    pub unmodelled_mass_kg: f64,
    pub unmodelled_cog_m: [f64; 3],
    /// Seeds noise and drift.
    pub seed: u64,
}

impl Default for SensorSettings {
    fn default() -> SensorSettings {
        SensorSettings {
            noise_force_n: 1.75,
            noise_torque_nm: 0.1,
            drift_force_n_per_sqrt_s: 0.02,
            drift_torque_nm_per_sqrt_s: 0.001,
            range_force_n: 50.0,
            range_torque_nm: 10.0,
            unmodelled_mass_kg: 0.0,
            unmodelled_cog_m: [0.0; 3],
            seed: 0,
        }
    }
}

impl SensorSettings {
    /// The defaults without noise or drift: the offset, the range and any payload error stay
    /// (`--ft-noise-n 0 --ft-noise-nm 0 --ft-drift-n 0 --ft-drift-nm 0`).
    pub fn noise_free() -> SensorSettings {
        SensorSettings {
            noise_force_n: 0.0,
            noise_torque_nm: 0.0,
            drift_force_n_per_sqrt_s: 0.0,
            drift_torque_nm_per_sqrt_s: 0.0,
            ..SensorSettings::default()
        }
    }
}

/// One sensor's state: its random numbers and its drift so far.
#[derive(Debug, Clone)]
pub struct FtSensor {
    settings: SensorSettings,
    rng: fastrand::Rng,
    drift: [f64; 6],
}

impl FtSensor {
    pub fn new(settings: SensorSettings) -> FtSensor {
        FtSensor {
            settings,
            // Its own stream, apart from the terrain's for the same seed.
            rng: fastrand::Rng::with_seed(settings.seed ^ 0x5EA5_0F7F_0000_0001),
            drift: [0.0; 6],
        }
    }

    /// Sets the mass the controller does not compensate (a new payload was set).
    pub fn set_unmodelled_mass(&mut self, mass_kg: f64, cog_m: [f64; 3]) {
        self.settings.unmodelled_mass_kg = mass_kg;
        self.settings.unmodelled_cog_m = cog_m;
    }

    /// The offset's drift so far (base axes).
    pub fn drift(&self) -> [f64; 6] {
        self.drift
    }

    /// One period of `dt`: what the sensor reports for the true `wrench` (base axes, torques
    /// about the flange) with the flange at `flange_rotation`.
    pub fn read(&mut self, wrench: &[f64; 6], flange_rotation: &UnitQuaternion<f64>, dt: f64) -> [f64; 6] {
        let s = self.settings;
        let mut reading = *wrench;
        // The unmodelled mass hangs from the flange: its weight, and its torque about the flange.
        let weight = Vector3::new(0.0, 0.0, -s.unmodelled_mass_kg * GRAVITY);
        let lever = flange_rotation * Vector3::from(s.unmodelled_cog_m);
        let torque = lever.cross(&weight);
        let gravity = [weight.x, weight.y, weight.z, torque.x, torque.y, torque.z];
        for i in 0..6 {
            let (noise, drift) = if i < 3 {
                (s.noise_force_n, s.drift_force_n_per_sqrt_s)
            } else {
                (s.noise_torque_nm, s.drift_torque_nm_per_sqrt_s)
            };
            self.drift[i] += drift * dt.sqrt() * standard_normal(&mut self.rng);
            reading[i] +=
                gravity[i] + SENSOR_BIAS[i] + self.drift[i] + noise * standard_normal(&mut self.rng);
        }
        // Saturation per axis of the sensor, which turns with the flange.
        let inverse = flange_rotation.inverse();
        let force = inverse * Vector3::new(reading[0], reading[1], reading[2]);
        let torque = inverse * Vector3::new(reading[3], reading[4], reading[5]);
        let force = flange_rotation * force.map(|f| f.clamp(-s.range_force_n, s.range_force_n));
        let torque = flange_rotation * torque.map(|t| t.clamp(-s.range_torque_nm, s.range_torque_nm));
        [force.x, force.y, force.z, torque.x, torque.y, torque.z]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.002;

    /// Mean and standard deviation of axis `axis` over `n` readings of `wrench`.
    fn scatter(sensor: &mut FtSensor, wrench: &[f64; 6], axis: usize, n: usize) -> (f64, f64) {
        let readings: Vec<f64> = (0..n)
            .map(|_| sensor.read(wrench, &UnitQuaternion::identity(), DT)[axis])
            .collect();
        let mean = readings.iter().sum::<f64>() / n as f64;
        let variance = readings.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        (mean, variance.sqrt())
    }

    /// Without drift, 20,000 readings scatter with the set σ (to 3 %) about the wrench plus the
    /// offset; the same seed gives the same readings, another seed others.
    #[test]
    fn the_noise_has_the_set_deviation_about_the_offset_and_is_seeded() {
        let settings = SensorSettings {
            drift_force_n_per_sqrt_s: 0.0,
            drift_torque_nm_per_sqrt_s: 0.0,
            ..SensorSettings::default()
        };
        let wrench = [10.0, 0.0, -5.0, 0.0, 0.5, 0.0];
        let (mean, sigma) = scatter(&mut FtSensor::new(settings), &wrench, 2, 20_000);
        assert!((sigma - 1.75).abs() < 0.03 * 1.75, "σ = {sigma}");
        assert!(
            (mean - (-5.0 + SENSOR_BIAS[2])).abs() < 4.0 * 1.75 / 20_000_f64.sqrt(),
            "{mean}"
        );
        for axis in 3..6 {
            let (_, sigma_torque) = scatter(&mut FtSensor::new(settings), &wrench, axis, 20_000);
            assert!(
                (sigma_torque - 0.1).abs() < 0.003,
                "axis {axis}: σ = {sigma_torque}"
            );
        }
        let read = |seed| {
            let mut sensor = FtSensor::new(SensorSettings { seed, ..settings });
            sensor.read(&wrench, &UnitQuaternion::identity(), DT)
        };
        assert_eq!(read(7), read(7));
        assert_ne!(read(7), read(8));
    }

    /// The drift is a random walk: over 100 sensors its spread after t seconds is σ_d √t (to 20 %)
    /// at t = 4 s and 16 s, so it doubles when the time quadruples.
    #[test]
    fn the_offset_drifts_as_a_random_walk() {
        let settings = SensorSettings {
            noise_force_n: 0.0,
            drift_force_n_per_sqrt_s: 0.05,
            ..SensorSettings::default()
        };
        let spread = |seconds: f64| {
            let drifts: Vec<f64> = (0..100)
                .map(|seed| {
                    let mut sensor = FtSensor::new(SensorSettings { seed, ..settings });
                    for _ in 0..(seconds / DT) as usize {
                        sensor.read(&[0.0; 6], &UnitQuaternion::identity(), DT);
                    }
                    sensor.drift()[0]
                })
                .collect();
            (drifts.iter().map(|d| d * d).sum::<f64>() / 100.0).sqrt()
        };
        for seconds in [4.0, 16.0] {
            let expected = 0.05 * f64::sqrt(seconds);
            let measured = spread(seconds);
            assert!(
                (measured - expected).abs() < 0.2 * expected,
                "{seconds} s: {measured} vs {expected}"
            );
        }
    }

    /// Without noise a reading is the wrench, the offset and the drift so far, exactly.
    #[test]
    fn without_noise_a_reading_is_wrench_offset_and_drift() {
        let settings = SensorSettings {
            noise_force_n: 0.0,
            noise_torque_nm: 0.0,
            drift_force_n_per_sqrt_s: 0.5,
            drift_torque_nm_per_sqrt_s: 0.05,
            ..SensorSettings::default()
        };
        let mut sensor = FtSensor::new(settings);
        let wrench = [3.0, -4.0, 5.0, 0.1, 0.2, -0.3];
        for _ in 0..1000 {
            let reading = sensor.read(&wrench, &UnitQuaternion::identity(), DT);
            let drift = sensor.drift();
            for i in 0..6 {
                assert!((reading[i] - (wrench[i] + SENSOR_BIAS[i] + drift[i])).abs() < 1e-12);
            }
        }
        assert!(sensor.drift().iter().all(|d| *d != 0.0), "it drifted");
    }

    /// Readings saturate at the range in the sensor's frame: 80 N down reads −50 N (plus nothing:
    /// the offset is inside the clamp); with the flange turned 90° about x the same force lies
    /// along the sensor's y and is clipped there.
    #[test]
    fn readings_saturate_at_the_range_along_the_sensors_axes() {
        let mut sensor = FtSensor::new(SensorSettings::noise_free());
        let reading = sensor.read(
            &[0.0, 0.0, -80.0, 0.0, 0.0, 20.0],
            &UnitQuaternion::identity(),
            DT,
        );
        assert_eq!(reading[2], -50.0);
        assert_eq!(reading[5], 10.0);
        assert!(
            (reading[0] - SENSOR_BIAS[0]).abs() < 1e-12,
            "an axis in range is untouched"
        );
        let turned = UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let reading = sensor.read(&[0.0, 0.0, -80.0, 0.0, 0.0, 0.0], &turned, DT);
        assert!((reading[2] + 50.0).abs() < 1e-9, "{reading:?}");
    }

    /// An uncompensated 0.2 kg at 5 cm along the flange's z weighs 1.96 N down, and with the
    /// flange pointing sideways (z along base x) it makes 0.2 · 9.81 · 0.05 N·m about base y.
    #[test]
    fn an_uncompensated_mass_adds_its_weight_and_its_moment() {
        let mut sensor = FtSensor::new(SensorSettings::noise_free());
        sensor.set_unmodelled_mass(0.2, [0.0, 0.0, 0.05]);
        let reading = sensor.read(&[0.0; 6], &UnitQuaternion::identity(), DT);
        assert!((reading[2] - SENSOR_BIAS[2] + 0.2 * GRAVITY).abs() < 1e-12);
        assert!(
            (reading[4] - SENSOR_BIAS[4]).abs() < 1e-12,
            "hanging straight down: no moment"
        );
        let sideways = UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        let reading = sensor.read(&[0.0; 6], &sideways, DT);
        let moment = 0.2 * GRAVITY * 0.05;
        assert!((reading[4] - SENSOR_BIAS[4] - moment).abs() < 1e-9, "{reading:?}");
    }
}
