//! The resolved routine: what the checker hands the compiler. Plain SI data (metres, radians,
//! seconds, newtons), every default filled in, every range already checked, so the compiler and
//! the control loop never see a unit or a name again.

use crate::geometry::Pose;
use crate::primitive::UserPrimitive;
use crate::source::Span;
use nalgebra::Vector3;

/// A checked routine with its controller, tool and cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Routine {
    pub name: String,
    /// Where the routine is defined (diagnostics from later stages point here).
    pub span: Span,
    pub start: Start,
    pub penetrate: Penetrate,
    /// `None` when the routine has no drag (the scoop starts where penetration ends).
    pub drag: Option<Drag>,
    pub scoop: Scoop,
    pub swivel: Option<Oscillation>,
    pub twist: Option<Oscillation>,
    pub dive: Option<Dive>,
    /// User primitives (Rhai), in the order the routine names them; evaluated when
    /// the routine compiles, on top of swivel and twist.
    pub primitives: Vec<UserPrimitive>,
    pub controller: Controller,
    pub tool: Tool,
    pub cell: Cell,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// Entry point p: where the cutting edge meets the surface, world frame (m).
    pub entry: Vector3<f64>,
    /// θ_base: yaw of the PDS plane (rad).
    pub heading: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penetrate {
    /// α (rad): 180° is horizontal, 90° a vertical plunge.
    pub attack: f64,
    /// d (m): depth of the edge below p at the end of penetration.
    pub depth: f64,
    /// Path speed (m/s).
    pub speed: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drag {
    /// l (m): horizontal travel along ĥ at depth d.
    pub length: f64,
    pub speed: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scoop {
    /// β (rad): elevation of x̂ above horizontal at the end of the rotation.
    pub close: f64,
    /// h (m): height of the edge above p at the end of the lift.
    pub lift: f64,
    /// Attitude rate of the rotation (rad/s).
    pub rate: f64,
    /// Speed of the vertical lift (m/s).
    pub speed: f64,
}

/// A sinusoidal attitude oscillation A·sin(ω (t − t0)) (swivel: yaw, twist: roll).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    /// A (rad).
    pub amplitude: f64,
    /// ω (rad/s); a frequency written in Hz has already been converted (ω = 2π f).
    pub omega: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dive {
    /// s ∈ [0, 1]; 0 is plain PDS.
    pub curve: f64,
}

impl Dive {
    /// Shortest bend (s·l)² / |p_ds − p| relative to the path's size |p_ds − p| + l: 10⁴ times
    /// f64's resolution (for the paper geometry, s ≥ 1e-6).
    pub const MIN_BEND: f64 = 1e-12;

    /// Whether the dive's bend can be resolved in f64: the bend is about (s·l)² / |p_ds − p|
    /// long, and arc lengths along it must stay far above f64's resolution of the path. One rule
    /// for the checker (a diagnostic at `curve`) and the compiler. `s = 0` is plain PDS: no bend.
    pub fn bend_resolvable(curve: f64, drag_length: f64, penetration_length: f64) -> bool {
        let second_leg = curve * drag_length;
        curve == 0.0
            || second_leg * second_leg / penetration_length
                >= Self::MIN_BEND * (penetration_length + drag_length)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// The Reactive Attractor Impedance Controller (the paper's eqs. 7–12).
    Raic,
    /// Standard impedance control: the attractor is the plan.
    Impedance,
}

/// Linear and angular parts of an isotropic gain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gain {
    /// Translation part (N/m for stiffness, N·s/m for damping).
    pub linear: f64,
    /// Rotation part (N·m/rad, N·m·s/rad).
    pub angular: f64,
}

/// A deadband: c_i and the width 1/s_i over which a gain falls from 1 to 0, as fractions of the
/// controller's force / torque limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    pub cutoff: f64,
    pub band: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    pub name: String,
    pub kind: ControllerKind,
    pub stiffness: Gain,
    pub damping: Gain,
    /// F_max (N) and T_max (N·m): they scale the bands only.
    pub force_limit: f64,
    pub torque_limit: f64,
    pub feedforward: Band,
    pub feedback: Band,
}

/// The scoop: its plates, capacity, pivot and flange mount, in the scoop frame (origin at the
/// middle of the cutting edge, x̂ toward the edge, ẑ the open side).
#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    pub name: String,
    /// Across the scoop (m).
    pub width: f64,
    /// From the back plate to the cutting edge (m).
    pub length: f64,
    /// Height of the side and back plates (m).
    pub side_height: f64,
    /// Volume it holds level-full (m³).
    pub capacity: f64,
    /// The point the scoop rotation turns about (scoop frame, m).
    pub pivot: Vector3<f64>,
    /// The flange's pose in the scoop frame: T_flange = T_scoop · flange.
    pub flange: Pose,
}

impl Tool {
    /// The flange pose that puts the scoop frame at `scoop` (what the arm's IK solves for).
    pub fn flange_pose(&self, scoop: &Pose) -> Pose {
        scoop * self.flange
    }
}

/// The point a protective stop takes the torque about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorquePoint {
    /// The scoop's cutting edge (the TCP).
    Tcp,
    /// The UR flange, where the e-Series wrist sensor measures.
    Flange,
}

impl TorquePoint {
    pub fn name(self) -> &'static str {
        match self {
            TorquePoint::Tcp => "tcp",
            TorquePoint::Flange => "flange",
        }
    }
}

/// The simulated cell's protective-stop rule: the wrench as its safety system sees it — the
/// force at the TCP, the torque about `about`, both after a first-order low-pass at
/// `filter_hz` (none when `None`) — against the two limits. The controller is fed the same
/// filtered wrench (with torques at the TCP).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProtectiveLimits {
    /// Largest |f| (N).
    pub force: f64,
    /// Largest |τ| about `about` (N·m).
    pub torque: f64,
    pub about: TorquePoint,
    /// Cutoff of the low-pass on the wrench (Hz), or none.
    pub filter_hz: Option<f64>,
}

/// The work cell: the terrain box and the limits every routine must respect.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub name: String,
    /// Box footprint and depth: min = (x0, y0, bottom z), max = (x1, y1, surface z) (m).
    pub box_min: Vector3<f64>,
    pub box_max: Vector3<f64>,
    /// When the simulated cell's safety system stops the arm.
    pub limits: ProtectiveLimits,
    /// Largest tool path speed (m/s) and attitude rate (rad/s) a routine may ask for.
    pub max_speed: f64,
    pub max_rate: f64,
    /// Acceleration bounds of the speed profiles (m/s², rad/s²).
    pub linear_accel: f64,
    pub angular_accel: f64,
    /// Joint position limit |q_i| (rad) and speed limit |q̇_i| (rad/s).
    pub joint_limit: f64,
    pub joint_speed: f64,
    /// The arm's parked joints, clear of the box: where `shovel robot home` brings it (rad).
    pub home: [f64; 6],
    /// How far above the box's surface the scoop's cutting edge and the flange rise, straight up,
    /// before any joint move (m).
    pub clearance: f64,
}

impl Cell {
    pub fn surface_z(&self) -> f64 {
        self.box_max.z
    }

    /// Whether a point is within the box's x–y footprint and above its bottom.
    pub fn contains_edge(&self, point: &Vector3<f64>) -> bool {
        const SLACK: f64 = 1e-9;
        point.x >= self.box_min.x - SLACK
            && point.x <= self.box_max.x + SLACK
            && point.y >= self.box_min.y - SLACK
            && point.y <= self.box_max.y + SLACK
            && point.z >= self.box_min.z - SLACK
    }
}
