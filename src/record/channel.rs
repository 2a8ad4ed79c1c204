//! The recording's channels: topic names and the schema each carries. The writer
//! registers them in this order when a recording is created, and writes the per-tick ones in
//! this order within every tick, so a file's layout follows from this table alone.

/// One channel of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// T_plan(t), `foxglove.PoseInFrame` in frame `base`.
    Plan,
    /// T_att(t), `foxglove.PoseInFrame` in frame `base`.
    Attractor,
    /// T(t), the controller pose (what is commanded), `foxglove.PoseInFrame` in frame `base`.
    Tool,
    /// The tool pose the arm reports: the simulated arm's, or the forward kinematics of the
    /// robot's `actual_q` (`foxglove.PoseInFrame`, frame `base`). It leaves T(t) where the arm
    /// lags or stops.
    Measured,
    /// T(t) again as the `base` → `tool` transform (`foxglove.FrameTransform`), for the 3D panel.
    Tf,
    /// The wrench f used by tick t (`shovel.Wrench`, N and N·m, world axes, at the TCP).
    Wrench,
    /// The diagonals of D and F used by tick t (`shovel.Gains`).
    Gains,
    /// Joint positions (rad) and velocities (rad/s) (`shovel.Joints`).
    Joints,
    /// The plan phase, or `settle` (`shovel.Phase`).
    Phase,
    /// P-stops, warnings, the run's end and its metrics (`foxglove.Log`).
    Events,
    /// Height maps (`foxglove.Grid`), at the start and the end of a simulated run, and after
    /// every scoop of a job.
    Terrain,
    /// One message per scoop of a job, when it ends (`shovel.Scoop`).
    Scoop,
}

impl Channel {
    pub const COUNT: usize = 12;

    /// Every channel, in registration order.
    pub const ALL: [Channel; Channel::COUNT] = [
        Channel::Plan,
        Channel::Attractor,
        Channel::Tool,
        Channel::Measured,
        Channel::Tf,
        Channel::Wrench,
        Channel::Gains,
        Channel::Joints,
        Channel::Phase,
        Channel::Events,
        Channel::Terrain,
        Channel::Scoop,
    ];

    /// The channels that carry exactly one message per tick, in the order a tick writes them:
    /// the first nine of [`Channel::ALL`] (the events and the terrain come at their moments).
    pub const PER_TICK: [Channel; 9] = {
        let mut out = [Channel::Plan; 9];
        let mut index = 0;
        while index < out.len() {
            out[index] = Channel::ALL[index];
            index += 1;
        }
        out
    };

    pub fn topic(self) -> &'static str {
        match self {
            Channel::Plan => "/plan",
            Channel::Attractor => "/attractor",
            Channel::Tool => "/tool",
            Channel::Measured => "/measured",
            Channel::Tf => "/tf",
            Channel::Wrench => "/wrench",
            Channel::Gains => "/gains",
            Channel::Joints => "/joints",
            Channel::Phase => "/phase",
            Channel::Events => "/events",
            Channel::Terrain => "/terrain",
            Channel::Scoop => "/scoop",
        }
    }

    /// The schema name (the `title` of its JSON Schema).
    pub fn schema(self) -> &'static str {
        match self {
            Channel::Plan | Channel::Attractor | Channel::Tool | Channel::Measured => "foxglove.PoseInFrame",
            Channel::Tf => "foxglove.FrameTransform",
            Channel::Wrench => "shovel.Wrench",
            Channel::Gains => "shovel.Gains",
            Channel::Joints => "shovel.Joints",
            Channel::Phase => "shovel.Phase",
            Channel::Events => "foxglove.Log",
            Channel::Terrain => "foxglove.Grid",
            Channel::Scoop => "shovel.Scoop",
        }
    }

    /// Position in [`Channel::ALL`] (for per-channel tables).
    pub fn index(self) -> usize {
        self as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_is_in_index_order_and_per_tick_is_a_prefix() {
        for (i, c) in Channel::ALL.iter().enumerate() {
            assert_eq!(c.index(), i);
        }
        assert_eq!(Channel::PER_TICK[..], Channel::ALL[..Channel::PER_TICK.len()]);
    }
}
