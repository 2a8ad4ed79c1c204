//! A checked `job` as plain SI data, as [`crate::routine`] is for a routine: what the checker
//! ([`crate::check::job_item`]) produces and the job runner ([`crate::run::job`]) consumes. A job
//! is scoop after scoop — routines used in turn at entry points laid out by a pattern, on a
//! surface assumed or found by touch — with a dump after every scoop, a way to end, and a policy
//! for a protective stop. The language reference is docs/jobs.md.

use crate::routine::{Routine, Start};
use crate::source::Span;
use nalgebra::Vector3;

/// What a protective stop (or a scoop the robot refuses) does to the job.
#[derive(Debug, Clone, PartialEq)]
pub enum AfterStop {
    /// The job ends with the stopped scoop.
    Stop,
    /// On to the next entry point.
    Skip,
    /// The same entry point once more with this routine (placed there as the first was).
    Retry(Box<Routine>),
}

impl AfterStop {
    pub fn name(&self) -> &'static str {
        match self {
            AfterStop::Stop => "stop",
            AfterStop::Skip => "skip",
            AfterStop::Retry(_) => "retry",
        }
    }
}

/// A guarded descent that finds the surface before each scoop: straight down from `above_m`
/// over the assumed surface at `speed_m_s` until the vertical force passes `force_n`, at most
/// `depth_m` below the assumed surface. The scoop's entry is then set relative to the contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    pub speed_m_s: f64,
    pub force_n: f64,
    pub above_m: f64,
    pub depth_m: f64,
}

/// Where each scoop's surface is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Surface {
    /// At the routine's entry height, as a lone routine assumes.
    Assume,
    Touch(Touch),
}

impl Surface {
    /// How far below the assumed surface a scoop may start (m): the touch's deepest descent.
    pub fn deepest_m(&self) -> f64 {
        match self {
            Surface::Assume => 0.0,
            Surface::Touch(touch) => touch.depth_m,
        }
    }
}

/// A rocking of the tilted scoop about the tilt axis, to shake out what sticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shake {
    pub amplitude_rad: f64,
    pub frequency_hz: f64,
    pub cycles: u32,
}

impl Shake {
    pub fn duration_s(&self) -> f64 {
        f64::from(self.cycles) / self.frequency_hz
    }
}

/// Emptying the scoop over a bin: carried level to `at` (the cutting edge's position, world
/// frame), tilted by `tilt_rad` about the horizontal axis across the scoop, held `hold_s`,
/// optionally shaken, and turned level again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dump {
    pub at: Vector3<f64>,
    pub tilt_rad: f64,
    pub hold_s: f64,
    pub shake: Option<Shake>,
}

/// Where the arm ends the job.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JobEnd {
    /// The cell's home joints.
    Home,
    /// Where the last dump left it.
    Stay,
}

/// A checked job.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    pub name: String,
    /// The job item's name (diagnostics about the whole job point here).
    pub span: Span,
    /// Used in turn: scoop k runs `routines[k % routines.len()]`; never empty.
    pub routines: Vec<Routine>,
    /// The entry points and headings, in the order they are dug; scoop k starts at
    /// `entries[k % entries.len()]` (a second pass over a line deepens the trench). Never empty.
    pub entries: Vec<Start>,
    /// How many scoops at most.
    pub scoops: usize,
    pub surface: Surface,
    pub dump: Dump,
    pub end: JobEnd,
    pub after_stop: AfterStop,
    /// The job ends once this much bank volume (cm³) has been dumped.
    pub target_volume_cm3: Option<f64>,
    /// No scoop starts that would end past this much job time (s).
    pub time_budget_s: Option<f64>,
}

impl Job {
    /// The routine and entry of scoop `k` (from 0).
    pub fn scoop(&self, k: usize) -> Option<(&Routine, &Start)> {
        let routine = self.routines.get(k % self.routines.len().max(1))?;
        let entry = self.entries.get(k % self.entries.len().max(1))?;
        Some((routine, entry))
    }
}

/// `routine` moved so that it starts at `entry` (its cell, tool and motion unchanged).
pub fn placed(routine: &Routine, entry: &Start) -> Routine {
    Routine {
        start: *entry,
        ..routine.clone()
    }
}

/// `entry` lowered by `depth_m` (a surface found below the assumed one).
pub fn lowered(entry: &Start, depth_m: f64) -> Start {
    let mut start = *entry;
    start.entry.z -= depth_m;
    start
}
