//! The realistic arm and sensor, shared by the emulator (`shovel emulate --arm realistic`) and
//! the simulator (`shovel sim --arm realistic`) so that both run under the same assumptions:
//! the UR5e's `servoj` follows its target late and smoothed ([`servo`]), and its built-in F/T
//! sensor reports the wrench with noise, a slowly drifting offset, the weight of any payload the
//! controller was not told about, and saturation at its range ([`sensor`]). Everything here is
//! plain data stepped once per 2 ms period, seeded, allocation-free: it runs inside the 500 Hz
//! tick of the simulator and the controller cycle of the emulator.
//!
//! What stays ideal in both: the joints follow the servo model exactly (no joint flexibility,
//! friction or torque limits), and the protective stop acts on the true wrench, since a UR's
//! safety system estimates the tool force from its joints, not from the F/T sensor. The sources
//! behind every default, and what the model leaves out, are in `docs/realistic.md`.

pub mod sensor;
pub mod servo;

pub use sensor::{FtSensor, SensorSettings};
pub use servo::ServoLag;

/// How the virtual arm and its sensor behave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmModel {
    /// Joints where the motion generator puts them, a noise-free sensor with a constant offset:
    /// the model every calibrated verdict and script test was made with.
    Ideal,
    /// `servoj` lag, sensor noise, drift, payload error and saturation.
    Realistic(SensorSettings),
}

impl ArmModel {
    /// The realistic model with its documented defaults.
    pub fn realistic() -> ArmModel {
        ArmModel::Realistic(SensorSettings::default())
    }

    /// The sensor's settings, when realistic.
    pub fn sensor(&self) -> Option<&SensorSettings> {
        match self {
            ArmModel::Ideal => None,
            ArmModel::Realistic(settings) => Some(settings),
        }
    }

    /// `ideal` or `realistic`, as the command line spells it.
    pub fn name(&self) -> &'static str {
        match self {
            ArmModel::Ideal => "ideal",
            ArmModel::Realistic(_) => "realistic",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names are the command line's spellings, and only the realistic model has a sensor.
    #[test]
    fn each_model_is_named_as_the_command_line_spells_it() {
        assert_eq!(ArmModel::Ideal.name(), "ideal");
        assert_eq!(ArmModel::realistic().name(), "realistic");
        assert_eq!(ArmModel::Ideal.sensor(), None);
        assert_eq!(ArmModel::realistic().sensor(), Some(&SensorSettings::default()));
    }
}
