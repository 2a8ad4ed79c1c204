//! Emptying the scoop between the scoops of a job, planned before anything moves and checked
//! like the approach: the straight rise out of the box to the clearance height
//! ([`super::retract::rise`]), a joint move carrying the scoop at the orientation the routine
//! left it in to the dump pose over the bin (kept clear of the box), the tilt about the
//! horizontal axis across the scoop (the cutting edge goes down, the load pours over it), the
//! hold, the shake (a rocking about the same axis) and the turn back to level. Sampled at the
//! control period ([`super::motion`]), so the robot path streams it through the servo program.

use super::approach::ApproachSettings;
use super::motion::{self, MotionError};
use super::retract;
use crate::geometry::Pose;
use crate::job::Dump;
use crate::robot::ur5e::{self, Joints};
use crate::routine::{Cell, Tool};
use crate::trajectory::{DT, periods_for};
use nalgebra::{Unit, Vector3};

/// The planned dump, one joint target per control period.
#[derive(Debug, Clone)]
pub struct DumpMotion {
    /// The rise to the clearance height (empty when the scoop is there already).
    pub rise: Vec<Joints>,
    /// The joint move to the dump pose, level.
    pub carry: Vec<Joints>,
    /// The tilt, the hold, the shake and the turn back, in order.
    pub empty: Vec<Joints>,
    /// Where in `empty` the scoop is tilted and still: the load has left it from here on.
    pub emptied_at: usize,
}

impl DumpMotion {
    /// Every target, in the order they are streamed.
    pub fn targets(&self) -> impl Iterator<Item = &Joints> {
        self.rise.iter().chain(&self.carry).chain(&self.empty)
    }

    pub fn duration_s(&self) -> f64 {
        (self.rise.len() + self.carry.len() + self.empty.len()) as f64 * DT
    }

    /// The joints it ends on (`start` when it has no motion at all).
    pub fn end(&self, start: &Joints) -> Joints {
        self.targets().last().copied().unwrap_or(*start)
    }
}

/// The horizontal axis across a scoop whose PDS plane has yaw `heading`: turning about it by a
/// positive angle takes the cutting edge (pointing along the drag) down.
pub fn tilt_axis(heading: f64) -> Unit<Vector3<f64>> {
    Unit::new_normalize(Vector3::new(-heading.sin(), heading.cos(), 0.0))
}

/// Plans the dump from `current` joints (the scoop as the routine left it) with the scoop's PDS
/// heading `heading`; the joint speed of the approach settings is the carry's peak joint speed
/// and the tilt's peak rate.
pub fn plan(
    current: &Joints,
    dump: &Dump,
    heading: f64,
    tool: &Tool,
    cell: &Cell,
    settings: &ApproachSettings,
) -> Result<DumpMotion, MotionError> {
    if !motion::positive(&[settings.joint_speed_rad_s, settings.rise_speed_m_s]) {
        return Err(MotionError::Settings(format!("{settings:?}")));
    }
    let rise = retract::rise_joints(current, tool, cell, settings.rise_speed_m_s)?;
    let top = rise.last().copied().unwrap_or(*current);
    let carried = ur5e::forward(&top) * tool.flange.inverse();
    let level = Pose::from_parts(dump.at.into(), carried.rotation);
    let dump_joints = ur5e::nearest(&tool.flange_pose(&level), &top).ok_or(MotionError::Unreachable {
        what: format!(
            "the dump pose at ({:.3}, {:.3}, {:.3}) m",
            dump.at.x, dump.at.y, dump.at.z
        ),
    })?;
    let carry = motion::joint_move(&top, &dump_joints, settings.joint_speed_rad_s);
    for q in &carry {
        motion::check_joint_limits(q, cell, "carry to the dump")?;
        motion::check_clearance(q, tool, cell, "to the dump pose")?;
    }
    let axis = tilt_axis(heading);
    let rate = settings.joint_speed_rad_s;
    let mut empty: Vec<Joints> = Vec::new();
    let mut at = dump_joints;
    let mut turn = |from: f64, to: f64, duration: f64, empty: &mut Vec<Joints>| {
        let turned = motion::turn(&level, &axis, (from, to), duration, &at, tool, "dump")?;
        let mut previous = at;
        for (_, q) in &turned {
            motion::check_joint_limits(q, cell, "dump")?;
            // A turn near a wrist singularity asks a joint for more than the turn's rate.
            motion::check_joint_speed(&previous, q, cell, "dump")?;
            previous = *q;
        }
        empty.extend(turned.into_iter().map(|(_, q)| q));
        at = empty.last().copied().unwrap_or(at);
        Ok::<(), MotionError>(())
    };
    let tilt = dump.tilt_rad;
    turn(0.0, tilt, motion::turn_duration(tilt, rate), &mut empty)?;
    let emptied_at = empty.len();
    let held = empty.last().copied().unwrap_or(dump_joints);
    empty.extend(std::iter::repeat_n(held, periods_for(dump.hold_s)));
    if let Some(shake) = dump.shake {
        let (amplitude, quarter) = (shake.amplitude_rad, 0.25 / shake.frequency_hz);
        for _ in 0..shake.cycles {
            turn(tilt, tilt + amplitude, quarter, &mut empty)?;
            turn(tilt + amplitude, tilt - amplitude, 2.0 * quarter, &mut empty)?;
            turn(tilt - amplitude, tilt, quarter, &mut empty)?;
        }
    }
    turn(tilt, 0.0, motion::turn_duration(tilt, rate), &mut empty)?;
    Ok(DumpMotion {
        rise,
        carry,
        empty,
        emptied_at,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::test_routines::stdlib_paper_routine;
    use crate::job::Shake;

    fn settings() -> ApproachSettings {
        crate::robot::config::RobotConfig::default().approach.settings()
    }

    /// The paper routine's last joints, from preflight.
    fn after_scoop() -> (crate::routine::Routine, Joints) {
        let routine = stdlib_paper_routine();
        let planned = crate::pipeline::compile_and_preflight(&routine, &routine.cell.home).expect("proves");
        let last = *planned.joints().last().expect("a motion");
        (routine, last)
    }

    fn bin(routine: &crate::routine::Routine) -> Dump {
        Dump {
            // Beside the box's -y side, 10 cm above its surface (as the library's jobs put it).
            at: Vector3::new(
                0.30,
                routine.cell.box_min.y - 0.10,
                routine.cell.surface_z() + 0.10,
            ),
            tilt_rad: 110f64.to_radians(),
            hold_s: 1.0,
            shake: None,
        }
    }

    fn scoop_pose(q: &Joints, tool: &Tool) -> Pose {
        ur5e::forward(q) * tool.flange.inverse()
    }

    #[test]
    fn the_dump_carries_the_scoop_level_to_the_bin_tilts_it_edge_down_and_turns_it_back() {
        let (routine, last) = after_scoop();
        let dump = bin(&routine);
        let heading = routine.start.heading;
        let planned = plan(&last, &dump, heading, &routine.tool, &routine.cell, &settings()).expect("plans");
        let carried = scoop_pose(planned.carry.last().expect("a carry"), &routine.tool);
        assert!((carried.translation.vector - dump.at).norm() < 1e-6);
        let before = scoop_pose(planned.rise.last().unwrap_or(&last), &routine.tool);
        assert!(crate::geometry::angle_between(&carried.rotation, &before.rotation) < 1e-6);
        // Tilted and held: the scoop is turned by the tilt, about the axis across it, in place.
        let tilted = scoop_pose(&planned.empty[planned.emptied_at], &routine.tool);
        let turned = tilted.rotation * carried.rotation.inverse();
        assert!(
            (turned.angle() - dump.tilt_rad).abs() < 1e-6,
            "{}",
            turned.angle()
        );
        let axis = turned.axis().expect("a turn");
        assert!((axis.into_inner() - tilt_axis(heading).into_inner()).norm() < 1e-6);
        assert!((tilted.translation.vector - dump.at).norm() < 1e-6);
        // The drag direction (along the heading) goes down: the edge leads the pour.
        let along = Vector3::new(heading.cos(), heading.sin(), 0.0);
        assert!((turned * along).z < -0.9);
        let hold = periods_for(dump.hold_s);
        assert!(
            planned.empty[planned.emptied_at..planned.emptied_at + hold]
                .iter()
                .all(|q| *q == planned.empty[planned.emptied_at])
        );
        // It ends level at the bin, every sample streamed in order: rise, carry, empty.
        let end = scoop_pose(&planned.end(&last), &routine.tool);
        assert!(crate::geometry::angle_between(&end.rotation, &carried.rotation) < 1e-6);
        assert!((end.translation.vector - dump.at).norm() < 1e-6);
        let streamed: Vec<&Joints> = planned.targets().collect();
        assert_eq!(
            streamed.len(),
            planned.rise.len() + planned.carry.len() + planned.empty.len()
        );
        assert_eq!(
            streamed.first().copied(),
            planned.rise.first().or(planned.carry.first())
        );
        assert_eq!(streamed.last().copied(), planned.empty.last());
        let seconds = streamed.len() as f64 * DT;
        assert!((planned.duration_s() - seconds).abs() < 1e-12);
    }

    #[test]
    fn a_shake_rocks_the_tilted_scoop_by_its_amplitude_for_its_cycles() {
        let (routine, last) = after_scoop();
        let plain = bin(&routine);
        let plain = Dump {
            tilt_rad: 90f64.to_radians(),
            ..plain
        };
        let shaken = Dump {
            shake: Some(Shake {
                amplitude_rad: 10f64.to_radians(),
                frequency_hz: 2.0,
                cycles: 3,
            }),
            ..plain
        };
        let (tool, cell, heading) = (&routine.tool, &routine.cell, routine.start.heading);
        let a = plan(&last, &plain, heading, tool, cell, &settings()).expect("plans");
        let b = plan(&last, &shaken, heading, tool, cell, &settings()).expect("plans");
        let extra = b.duration_s() - a.duration_s();
        assert!(
            (extra - 1.5).abs() < 0.01,
            "three cycles at 2 Hz add 1.5 s, not {extra}"
        );
        let carried = scoop_pose(b.carry.last().expect("a carry"), tool);
        let widest = b
            .empty
            .iter()
            .map(|q| (scoop_pose(q, tool).rotation * carried.rotation.inverse()).angle())
            .fold(0.0, f64::max);
        assert!(
            (widest - (plain.tilt_rad + 10f64.to_radians())).abs() < 1e-3,
            "{}",
            widest.to_degrees()
        );
    }

    /// Whatever the heading, a positive turn about the axis across the scoop takes the direction
    /// of the drag down, and the axis is horizontal and across it.
    #[test]
    fn the_tilt_axis_is_across_the_scoop_and_a_positive_tilt_takes_the_edge_down() {
        for heading in [
            0.0,
            0.5,
            std::f64::consts::FRAC_PI_2,
            2.0,
            std::f64::consts::PI,
            -1.2,
        ] {
            let axis = tilt_axis(heading);
            let along = Vector3::new(f64::cos(heading), f64::sin(heading), 0.0);
            assert!(
                axis.z.abs() < 1e-15 && axis.dot(&along).abs() < 1e-15,
                "{heading}"
            );
            let turned = nalgebra::UnitQuaternion::from_axis_angle(&axis, 0.3) * along;
            assert!((turned.z + 0.3f64.sin()).abs() < 1e-12, "{heading}: {turned:?}");
        }
    }

    /// A mount that is not its own inverse: the carried pose is the scoop's, not the flange's.
    #[test]
    fn the_dump_pose_is_the_cutting_edge_s_with_any_mount() {
        let (mut routine, _) = after_scoop();
        crate::compile::test_routines::offset_mount(&mut routine.tool);
        let planned = crate::pipeline::compile_and_preflight(&routine, &routine.cell.home).expect("proves");
        let last = *planned.joints().last().expect("a motion");
        let dump = bin(&routine);
        let motion = plan(
            &last,
            &dump,
            routine.start.heading,
            &routine.tool,
            &routine.cell,
            &settings(),
        )
        .expect("plans");
        let carried = scoop_pose(motion.carry.last().expect("a carry"), &routine.tool);
        assert!(
            (carried.translation.vector - dump.at).norm() < 1e-6,
            "{carried:?}"
        );
        let before = scoop_pose(motion.rise.last().unwrap_or(&last), &routine.tool);
        assert!(crate::geometry::angle_between(&carried.rotation, &before.rotation) < 1e-6);
    }

    #[test]
    fn a_dump_out_of_reach_is_refused_naming_the_pose() {
        let (routine, last) = after_scoop();
        let far = Dump {
            at: Vector3::new(3.0, 0.0, 0.0),
            ..bin(&routine)
        };
        let err =
            plan(&last, &far, 0.0, &routine.tool, &routine.cell, &settings()).expect_err("out of reach");
        assert!(
            err.to_string()
                .contains("the dump pose at (3.000, 0.000, 0.000) m"),
            "{err}"
        );
    }
}
