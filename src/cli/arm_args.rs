//! The flags that choose and set the virtual arm and sensor, shared by `shovel sim` and `shovel
//! emulate` (the model is `backend::realistic`, documented in docs/realistic.md), and the
//! emulator's speed-slider schedule.

use crate::backend::realistic::{ArmModel, SensorSettings};
use crate::emulate::controller::SpeedChange;
use clap::ValueEnum;

/// The virtual arm and sensor, for `sim` and `emulate` alike (docs/realistic.md).
#[derive(Debug, Clone, clap::Args)]
pub struct ArmArgs {
    /// `ideal`: the joints follow every command exactly and the F/T sensor is noise-free (the
    /// model the library's verdicts were calibrated with); `realistic`: servoj's lag, sensor
    /// noise, drift, payload error and saturation, each set by the flags below.
    #[arg(long, value_enum, default_value_t = ArmKind::Ideal)]
    pub arm: ArmKind,
    /// Realistic sensor: noise per force axis, one standard deviation per 2 ms reading (N).
    #[arg(long, value_name = "N", default_value_t = 1.75)]
    pub ft_noise_n: f64,
    /// Realistic sensor: noise per torque axis (N·m).
    #[arg(long, value_name = "NM", default_value_t = 0.1)]
    pub ft_noise_nm: f64,
    /// Realistic sensor: random-walk drift of the force offset (N/√s).
    #[arg(long, value_name = "N_PER_SQRT_S", default_value_t = 0.02)]
    pub ft_drift_n: f64,
    /// Realistic sensor: random-walk drift of the torque offset (N·m/√s).
    #[arg(long, value_name = "NM_PER_SQRT_S", default_value_t = 0.001)]
    pub ft_drift_nm: f64,
    /// Realistic sensor: force range per sensor axis (N); readings saturate there.
    #[arg(long, value_name = "N", default_value_t = 50.0)]
    pub ft_range_n: f64,
    /// Realistic sensor: torque range per sensor axis (N·m).
    #[arg(long, value_name = "NM", default_value_t = 10.0)]
    pub ft_range_nm: f64,
}

/// `--arm`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ArmKind {
    Ideal,
    Realistic,
}

/// `AT_S:FRACTION`, a time at or after 0 and a fraction in 0–1.
pub(super) fn speed_change(text: &str) -> Result<SpeedChange, String> {
    let (at, fraction) = text
        .split_once(':')
        .ok_or_else(|| format!("`{text}` is not AT_S:FRACTION (e.g. `20:0.5`)"))?;
    let number = |what: &str, part: &str| {
        part.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{part}` in `{text}` is not a number ({what})"))
    };
    let (at_s, fraction) = (number("the time in s", at)?, number("the fraction", fraction)?);
    if at_s < 0.0 {
        return Err(format!("the time in `{text}` is before the emulator started"));
    }
    if !(0.0..=1.0).contains(&fraction) {
        return Err(format!("the fraction in `{text}` is not in 0–1"));
    }
    Ok(SpeedChange { at_s, fraction })
}

impl ArmArgs {
    /// The model these flags ask for; a realistic sensor's setting out of range is refused.
    pub fn model(&self, seed: u64) -> Result<crate::backend::realistic::ArmModel, String> {
        if self.arm == ArmKind::Ideal {
            return Ok(ArmModel::Ideal);
        }
        let settings = SensorSettings {
            noise_force_n: self.ft_noise_n,
            noise_torque_nm: self.ft_noise_nm,
            drift_force_n_per_sqrt_s: self.ft_drift_n,
            drift_torque_nm_per_sqrt_s: self.ft_drift_nm,
            range_force_n: self.ft_range_n,
            range_torque_nm: self.ft_range_nm,
            seed,
            ..SensorSettings::default()
        };
        for (flag, value, positive) in [
            ("--ft-noise-n", self.ft_noise_n, false),
            ("--ft-noise-nm", self.ft_noise_nm, false),
            ("--ft-drift-n", self.ft_drift_n, false),
            ("--ft-drift-nm", self.ft_drift_nm, false),
            ("--ft-range-n", self.ft_range_n, true),
            ("--ft-range-nm", self.ft_range_nm, true),
        ] {
            let fine = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
            if !fine {
                let wanted = if positive { "above 0" } else { "0 or more" };
                return Err(format!("`{flag}` is {value}; it must be {wanted}"));
            }
        }
        Ok(ArmModel::Realistic(settings))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flags(arm: ArmKind) -> ArmArgs {
        ArmArgs {
            arm,
            ft_noise_n: 1.75,
            ft_noise_nm: 0.1,
            ft_drift_n: 0.02,
            ft_drift_nm: 0.001,
            ft_range_n: 50.0,
            ft_range_nm: 10.0,
        }
    }

    /// `AT_S:FRACTION` with a time from 0 and a fraction in 0–1; anything else is refused with
    /// what is wrong.
    #[test]
    fn a_speed_change_is_a_time_and_a_fraction() {
        let change = speed_change(" 8 : 0.5").expect("reads");
        assert_eq!((change.at_s, change.fraction), (8.0, 0.5));
        assert_eq!(speed_change("0:0").map(|c| (c.at_s, c.fraction)), Ok((0.0, 0.0)));
        assert_eq!(speed_change("2:1").map(|c| c.fraction), Ok(1.0));
        for (text, said) in [
            ("8", "is not AT_S:FRACTION"),
            ("x:0.5", "`x` in `x:0.5` is not a number (the time in s)"),
            ("8:inf", "is not a number (the fraction)"),
            ("-1:0.5", "before the emulator started"),
            ("8:1.5", "the fraction in `8:1.5` is not in 0–1"),
            ("8:-0.1", "is not in 0–1"),
        ] {
            let error = speed_change(text).expect_err(text);
            assert!(error.contains(said), "{text}: {error}");
        }
    }

    /// `--arm realistic` takes the sensor flags and the seed; `--arm ideal` is the ideal model
    /// whatever they say; a negative noise or drift and a range at or below zero are refused.
    #[test]
    fn the_arm_flags_make_the_model_and_refuse_impossible_sensors() {
        assert_eq!(flags(ArmKind::Ideal).model(3), Ok(ArmModel::Ideal));
        for kind in [ArmKind::Ideal, ArmKind::Realistic] {
            let spelled = kind.to_possible_value().expect("a value").get_name().to_owned();
            let model = flags(kind).model(0).expect("a model");
            assert_eq!(
                spelled,
                model.name(),
                "the banner names the model as `--arm` does"
            );
        }
        let wild = ArmArgs {
            ft_noise_n: -1.0,
            ..flags(ArmKind::Ideal)
        };
        assert_eq!(wild.model(3), Ok(ArmModel::Ideal));
        // Every flag away from its default, so each is seen to arrive.
        let realistic = ArmArgs {
            arm: ArmKind::Realistic,
            ft_noise_n: 0.0,
            ft_noise_nm: 0.2,
            ft_drift_n: 0.05,
            ft_drift_nm: 0.003,
            ft_range_n: 30.0,
            ft_range_nm: 5.0,
        };
        let Ok(ArmModel::Realistic(sensor)) = realistic.model(3) else {
            panic!("a realistic model");
        };
        assert_eq!(
            sensor,
            SensorSettings {
                noise_force_n: 0.0,
                noise_torque_nm: 0.2,
                drift_force_n_per_sqrt_s: 0.05,
                drift_torque_nm_per_sqrt_s: 0.003,
                range_force_n: 30.0,
                range_torque_nm: 5.0,
                seed: 3,
                ..SensorSettings::default()
            }
        );
        for (bad, flag) in [
            (
                ArmArgs {
                    ft_noise_n: -0.1,
                    ..flags(ArmKind::Realistic)
                },
                "--ft-noise-n",
            ),
            (
                ArmArgs {
                    ft_noise_nm: f64::NAN,
                    ..flags(ArmKind::Realistic)
                },
                "--ft-noise-nm",
            ),
            (
                ArmArgs {
                    ft_drift_n: -1.0,
                    ..flags(ArmKind::Realistic)
                },
                "--ft-drift-n",
            ),
            (
                ArmArgs {
                    ft_drift_nm: -1.0,
                    ..flags(ArmKind::Realistic)
                },
                "--ft-drift-nm",
            ),
            (
                ArmArgs {
                    ft_range_n: 0.0,
                    ..flags(ArmKind::Realistic)
                },
                "--ft-range-n",
            ),
            (
                ArmArgs {
                    ft_range_nm: -2.0,
                    ..flags(ArmKind::Realistic)
                },
                "--ft-range-nm",
            ),
        ] {
            let error = bad.model(0).expect_err(flag);
            assert!(error.starts_with(&format!("`{flag}` is")), "{error}");
        }
    }
}
