//! The terrain simulator: a bed over the cell's box, a granular medium that pushes back on the
//! scoop, force chains, arching at the mouth, fibres, buried rigid obstacles and the scoop's
//! contents. It sits behind the simulator backend (and the virtual UR5e); the control loop
//! never sees it. The model, its sources and its constants are documented in
//! `docs/simulator.md`.
//!
//! # One step ([`TerrainModel::step`]), in order
//! 1. **Motion** ([`motion`]): the scoop's axes, displacement, velocity and the path velocity
//!    forces take their directions from.
//! 2. **Cut** ([`resistance`], [`heightmap`]): samples along the edge lower the bed to the edge
//!    (the swept cut) and meet the Fundamental Earthmoving Equation's force for the bed just
//!    ahead, at the loose (critical-state) strength, with cohesion and the heap's surcharge; the
//!    fibres' network is torn across the front. Samples inside a stone cut nothing.
//! 3. **Intake** ([`contents`], [`mouth`]): the cut enters the scoop up to the room it has in its
//!    attitude, unless an arch closes the mouth; the rest is spoil heaped ahead. What exceeds
//!    the capacity spills onto the bed; the heap's overflow runs into windrows.
//! 4. **Fibres** ([`fibres`]) drag a share back out as the scoop leaves the bed.
//! 5. **Plates and faces** ([`plates`], [`resistance`], [`obstacles`]): every element below the
//!    bed feels resistive-force-theory stress for the bed's state there (dense or loosened) and
//!    wall friction; a plate sweeping through the bed loosens it. A full or arched scoop meets
//!    the bed with its mouth as a face instead of cutting; a filled scoop's load pushes its lid
//!    against the overburden. Downward and upward faces bear on the overburden around the scoop.
//! 6. **Chains** ([`chains`]): the dense bed's excess strength at the cutting face, stick–slip.
//! 7. **Obstacles, bulldozing, payload**: stone and bedrock contact, the heap shoved ahead, the
//!    held material's weight.
//!
//! The sum is the wrench the terrain exerts on the tool, [fx, fy, fz, τx, τy, τz] in world axes
//! with torques about the TCP at `to`. Resistances are position-based at the scale of a
//! millimetre (an elastic engagement of the bed before it fails, a Dahl stick for friction):
//! a velocity switch would be a damper of tens of kN·s/m that the explicit 2 ms loop cannot
//! integrate.

// Guards are written `!(x > 0.0)` on purpose: NaN fails them too.
#![allow(clippy::neg_cmp_op_on_partial_ord, reason = "`!(x > 0.0)` also rejects NaN")]

pub mod chains;
pub mod contents;
pub mod fibres;
pub mod heightmap;
pub mod motion;
pub mod mouth;
pub mod obstacles;
pub mod plates;
pub mod resistance;
pub mod spec;
#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;

pub use heightmap::HeightMapView;

use crate::geometry::Pose;
use crate::routine::{Cell, Tool};
use chains::{ChainInput, ForceChains, standard_normal};
use contents::{Contents, front_share, side_share};
use fibres::FibreNetwork;
use heightmap::HeightMap;
use motion::{Motion, PathFilter};
use mouth::{Mouth, MouthInput};
use nalgebra::{Vector3, Vector6};
use obstacles::{ContactSum, Obstacle, STICK_TRAVEL};
use plates::{Plate, Plates};
use resistance::{BedResistance, EarthmovingTable, GRAVITY, MAX_RAKE, MIN_RAKE, cutting_force, dissipative};
use spec::Terrain;

/// Elastic travel of the bed ahead of a face before it fails (m) \[est\]: about 1 % strain of
/// a 10 cm failure zone, the order of the peak-strength strain of loose granular soils.
pub const ELASTIC_TRAVEL: f64 = 1e-3;

/// Impossible geometry for a terrain model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerrainError {
    #[error("the terrain box is {size_x} m × {size_y} m × {depth} m; every side must be a positive length")]
    Box { size_x: f64, size_y: f64, depth: f64 },
    #[error(
        "`resolution` {resolution} m gives {cells} height-map cells; it must be positive, at most the box's size and give at most 1000000 cells"
    )]
    Resolution { resolution: f64, cells: usize },
    #[error("the scoop is {width} m × {length} m × {height} m; every plate must have a positive size")]
    Tool { width: f64, length: f64, height: f64 },
}

/// Where the volume cut from the bed has gone (m³, in-situ): `removed = held + heaped + falling
/// + returned + lost + dumped` exactly, and the bed's volume has fallen by `removed − returned`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VolumeBalance {
    /// Cut from the bed by the edge so far (gross).
    pub removed: f64,
    /// Spilled, dragged out or dropped from the heap back onto the bed.
    pub returned: f64,
    /// Fell outside the box.
    pub lost: f64,
    /// Emptied out of the scoop into a bin outside the box ([`TerrainModel::dump`]).
    pub dumped: f64,
    /// In the scoop now.
    pub held: f64,
    /// Heaped ahead of the edge now.
    pub heaped: f64,
    /// Spilled and still gathering before it lands (at most a few cm³).
    pub falling: f64,
    /// How much the bed's volume has fallen since the start (recomputed from the map: O(cells),
    /// not for the loop).
    pub bed_loss: f64,
}

/// The terrain's wrench split by cause, each [f; τ] like the total (for recordings and tests).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WrenchParts {
    /// FEE cutting force on the edge (with cohesion and surcharge).
    pub cutting: Vector6<f64>,
    /// RFT and wall friction on the steel plates.
    pub plates: Vector6<f64>,
    /// RFT on the load's faces: the blocked mouth and the filled lid.
    pub faces: Vector6<f64>,
    /// Force chains.
    pub chains: Vector6<f64>,
    /// The heap shoved ahead of a full scoop.
    pub bulldozing: Vector6<f64>,
    /// The fibre network: torn at the front, and its tether.
    pub fibres: Vector6<f64>,
    /// Rock and bedrock contact.
    pub obstacles: Vector6<f64>,
    /// Weight of the held material.
    pub payload: Vector6<f64>,
}

impl WrenchParts {
    pub fn total(&self) -> Vector6<f64> {
        self.cutting
            + self.plates
            + self.faces
            + self.chains
            + self.bulldozing
            + self.fibres
            + self.obstacles
            + self.payload
    }
}

/// Events the model has counted in a trial (for tests and reports).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Chains that gave way at capacity.
    pub chain_releases: u64,
    /// Loaded chain networks that buckled as the face turned.
    pub chain_buckles: u64,
    /// Arches that closed the mouth.
    pub arches: u64,
}

fn wrench(force: Vector3<f64>, torque: Vector3<f64>) -> Vector6<f64> {
    Vector6::new(force.x, force.y, force.z, torque.x, torque.y, torque.z)
}

/// The scoop dimensions the model uses (m, m³).
#[derive(Debug, Clone, Copy)]
struct ScoopShape {
    width: f64,
    length: f64,
    height: f64,
    /// How high the load can stand in the scoop: the side height less half a grain's thickness.
    /// A grain whose centre is above the rim is not held — it rolls off — so a load of grains as
    /// large as the scoop is deep fills it far less than a fine one \[est: a geometric bound\].
    held_height: f64,
    /// What it holds level-full of this material (m³): the tool's capacity × held / side height,
    /// less what the wall layers cannot pack ([`contents::wall_packing`]).
    capacity: f64,
}

/// Bulk numbers of the material, derived once.
#[derive(Debug, Clone, Copy)]
struct Bulk {
    density: f64,
    /// γ = ρ g (N/m³).
    unit_weight: f64,
    cohesion: f64,
    repose: f64,
    tan_repose: f64,
    sin_repose: f64,
    tan_friction: f64,
    cos_wall: f64,
    sin_wall: f64,
    grain: f64,
    /// Chain capacity factor of the grains' shape: 1 + interlock (1 − roundness).
    interlock: f64,
    dilatancy: f64,
}

/// Per-element state: how far the bed ahead of it is loaded (0–1), its friction stick (m), and
/// where it last loosened the bed (world x, y).
#[derive(Debug, Clone, Copy, Default)]
struct ElementState {
    engagement: f64,
    stick: Vector3<f64>,
    loosened_at: Option<[f64; 2]>,
}

/// Rough surface amplitude as a share of the grain size \[est\].
const ROUGHNESS_PER_GRAIN: f64 = 0.25;
/// Largest roughness amplitude (m) \[est\].
const MAX_ROUGHNESS: f64 = 0.01;
/// Spilled material falling on one spot is gathered up to this volume (m³) before it lands.
const FALLING_BATCH: f64 = 2e-6;
/// Spills within this distance (m) of the last one build the same pile.
const PILE_SPOT_RADIUS: f64 = 0.01;
/// How full (of its room in the present attitude) a scoop is when its mouth starts acting as a
/// face; fully a face when full \[est\].
const FULL_FROM: f64 = 0.85;

/// Material on its way back to the bed: the current pile's spot, what is still falling onto it
/// and what has already landed there (m³).
#[derive(Debug, Clone, Copy, Default)]
struct Falling {
    spot: [f64; 2],
    pending: f64,
    pile: f64,
}

/// How far ahead of the edge a heap left behind lands (m) \[est\].
const HEAP_OFFSET: f64 = 0.03;
/// How far beside the scoop's sides the heap's overflow lands (m) \[est\].
const WINDROW_OFFSET: f64 = 0.02;
/// The overflow lands in batches of this volume (m³): windrows form along the drag.
const WINDROW_BATCH: f64 = 10e-6;

/// What the edge did in one step.
#[derive(Debug, Clone, Copy, Default)]
struct EdgeCut {
    /// Bank volume cut (m³).
    volume: f64,
    mean_depth: f64,
    in_bed: bool,
    /// The cutting force and its torque at the loose strength, before blocking.
    force: Vector3<f64>,
    torque: Vector3<f64>,
    /// Relative density of the bed ahead of the edge, depth-weighted.
    density_ahead: f64,
    /// The fibre network's strength times the front's submerged area (N).
    tear: f64,
}

/// All terrain state of one trial; buffers are allocated in [`TerrainModel::new`] only.
#[derive(Debug, Clone)]
pub struct TerrainModel {
    bulk: Bulk,
    shape: ScoopShape,
    map: HeightMap,
    initial_bed_volume: f64,
    plates: Plates,
    elements: Vec<ElementState>,
    bed: BedResistance,
    fee: EarthmovingTable,
    chains: ForceChains,
    mouth: Mouth,
    fibres: Option<FibreNetwork>,
    obstacles: [Option<Obstacle>; 2],
    obstacle_stick: [Vector3<f64>; 2],
    contents: Contents,
    /// Most heap the edge pushes (m³): a prism of the scoop's width and side height at the
    /// repose angle, w H² / (2 tan ψ).
    heap_limit: f64,
    removed: f64,
    returned: f64,
    lost: f64,
    dumped: f64,
    falling: Falling,
    /// Heap overflow not yet landed beside the cut (m³).
    windrow: f64,
    rng: fastrand::Rng,
    parts: WrenchParts,
    in_bed: bool,
    /// Width-averaged cut depth at the last step (m).
    mean_depth: f64,
    path: PathFilter,
    /// How far the bed ahead of the edge is loaded, 0–1: it grows with the edge's advance over
    /// [`ELASTIC_TRAVEL`] and falls as the edge backs off, so a stalled edge keeps its load.
    engagement: f64,
    /// The bed's relative density as prepared for this trial.
    packing: f64,
}

/// Adds the contact of `point` (at `arm` from the TCP, moved by `moved()` this step) with each
/// obstacle `near` marks to `contacts`; whether the point is inside any of them. Always inlined:
/// as a call it costs the step ~550 instructions a tick (callgrind) in the two loops it serves.
#[inline(always)]
fn touch(
    obstacles: &[Option<Obstacle>; 2],
    near: [bool; 2],
    point: &Vector3<f64>,
    arm: &Vector3<f64>,
    moved: impl Fn() -> Vector3<f64>,
    contacts: &mut [ContactSum; 2],
) -> bool {
    let mut inside = false;
    for ((obstacle, sum), _) in obstacles
        .iter()
        .zip(contacts.iter_mut())
        .zip(near)
        .filter(|x| x.1)
    {
        if let Some((penetration, normal)) = obstacle.as_ref().and_then(|o| o.penetration(point)) {
            sum.add(penetration, &normal, arm, &moved());
            inside = true;
        }
    }
    inside
}

impl TerrainModel {
    /// Builds the bed (seeded roughness and packing), the scoop's elements and the obstacles.
    pub fn new(terrain: &Terrain, cell: &Cell, tool: &Tool, seed: u64) -> Result<Self, TerrainError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(tool.width) && positive(tool.length) && positive(tool.side_height)) {
            return Err(TerrainError::Tool {
                width: tool.width,
                length: tool.length,
                height: tool.side_height,
            });
        }
        let material = &terrain.material;
        let held_height = (tool.side_height - 0.5 * material.thickness.max(0.0)).max(0.1 * tool.side_height);
        let shape = ScoopShape {
            width: tool.width,
            length: tool.length,
            height: tool.side_height,
            held_height,
            capacity: tool.capacity.max(0.0) * held_height / tool.side_height
                * contents::wall_packing(
                    tool.width,
                    tool.length,
                    held_height,
                    material.grain,
                    material.thickness,
                    material.roundness,
                ),
        };
        let model = &terrain.model;
        let mut rng = fastrand::Rng::with_seed(seed);
        let roughness = (ROUGHNESS_PER_GRAIN * material.grain).clamp(0.0, MAX_ROUGHNESS);
        let map = HeightMap::new(cell, terrain.resolution, roughness, &mut rng)?;
        let packing =
            (model.packing + model.packing_scatter.max(0.0) * standard_normal(&mut rng)).clamp(0.0, 1.0);
        let map = map.with_packing(packing);
        let footprint_min = [cell.box_min.x, cell.box_min.y];
        let footprint_max = [cell.box_max.x, cell.box_max.y];
        let grain = material.grain.max(1e-6);
        let chains = ForceChains::new(model.chains, grain, &mut rng);
        let plates = Plates::new(tool, map.cell_size());
        Ok(Self {
            bulk: Bulk {
                density: material.density,
                unit_weight: material.density * GRAVITY,
                cohesion: material.cohesion,
                repose: material.repose,
                tan_repose: material.repose.tan(),
                sin_repose: material.repose.sin(),
                tan_friction: material.friction.tan(),
                cos_wall: material.wall_friction.cos(),
                sin_wall: material.wall_friction.sin(),
                grain,
                interlock: 1.0 + model.chains.interlock.max(0.0) * (1.0 - material.roundness).clamp(0.0, 1.0),
                dilatancy: model.dilatancy.max(0.0),
            },
            shape,
            initial_bed_volume: map.volume(),
            elements: vec![ElementState::default(); plates.elements.len()],
            plates,
            map,
            bed: BedResistance::new(material, model),
            fee: EarthmovingTable::new(material),
            chains,
            mouth: Mouth::new(
                grain,
                model.clogging,
                model.chains.buckling,
                model.chains.reversal * grain,
            ),
            fibres: material.fibres.map(|f| FibreNetwork::new(f, &mut rng)),
            obstacles: [
                terrain.rock.map(Obstacle::Rock),
                terrain
                    .bedrock
                    .and_then(|b| Obstacle::bedrock(&b, footprint_min, footprint_max)),
            ],
            obstacle_stick: [Vector3::zeros(); 2],
            contents: Contents::default(),
            heap_limit: shape.width * shape.height * shape.height / (2.0 * material.repose.tan().max(0.1)),
            removed: 0.0,
            returned: 0.0,
            lost: 0.0,
            dumped: 0.0,
            falling: Falling::default(),
            windrow: 0.0,
            rng,
            parts: WrenchParts::default(),
            in_bed: false,
            mean_depth: 0.0,
            path: PathFilter::default(),
            engagement: 0.0,
            packing,
        })
    }

    /// Advances one control period: the scoop frame moved from `from` to `to` (world) over `dt`
    /// (s). Returns the wrench the terrain and obstacles exert on the tool, [f; τ] in world axes,
    /// torques about the TCP at `to`. Allocation-free; a non-finite pose or a non-positive `dt`
    /// changes nothing and returns zero.
    pub fn step(&mut self, from: &Pose, to: &Pose, dt: f64) -> Vector6<f64> {
        let finite = |pose: &Pose| {
            pose.translation.vector.iter().all(|v| v.is_finite())
                && pose.rotation.coords.iter().all(|v| v.is_finite())
        };
        if !(dt > 0.0 && dt.is_finite() && finite(from) && finite(to)) {
            self.parts = WrenchParts::default();
            return Vector6::zeros();
        }
        let mut parts = WrenchParts::default();
        let mut contacts = [ContactSum::default(); 2];

        // 1. Motion.
        let m = self
            .path
            .motion(from, to, dt, self.map.cell_size(), self.shape.width);

        // 2. Cut. Rake: the floor's angle to horizontal (the FEE is a horizontal-cutting model).
        let rake = (-m.x_axis.z).clamp(-1.0, 1.0).asin().clamp(MIN_RAKE, MAX_RAKE);
        let sin_rake = rake.sin();
        // The obstacles the scoop may touch this step: the edge and the plates test only those.
        let near = self.obstacles_near(&m.tcp);
        let edge = self.cut(&m, rake, near, &mut contacts);
        self.removed += edge.volume;

        // 3. Intake.
        let (capacity, taken_in) = self.take_in(&m, &edge);

        // 4. Fibres.
        if let Some(pull) = self.pull_fibres(&m, &edge, taken_in) {
            parts.fibres = pull;
        }

        // 5. Plates and faces. The front is a face as far as an arch closes it or the load fills it.
        let fullness = if capacity > 0.0 {
            ((self.contents.held / capacity - FULL_FROM) / (1.0 - FULL_FROM)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let blocked = self.mouth.blocked().max(fullness);
        let fill = (self.contents.held / self.shape.capacity.max(1e-12)).clamp(0.0, 1.0);
        parts.cutting = wrench(edge.force, edge.torque) * (1.0 - blocked);
        if edge.tear > 0.0 {
            // Torn along the chip's inclined face while material flows in, across the blocked
            // mouth once it does not; against the front's path.
            let sin_rake = rake.sin();
            let tear = edge.tear * ((1.0 - blocked) / sin_rake + blocked);
            let against = -m.path_velocity.try_normalize(1e-9).unwrap_or(m.cut_direction);
            let lever = -m.x_axis * (edge.mean_depth / (3.0 * sin_rake));
            parts.fibres += wrench(against * tear, lever.cross(&(against * tear)));
        }
        let pressed = self.press(&m, blocked, fill, near, &mut contacts);
        parts.plates = pressed.steel;
        parts.faces = pressed.faces;

        // 6. Chains: the dense bed's excess over the front's loose resistance.
        let front_loose = edge.force.norm() * (1.0 - blocked) + pressed.mouth_force;
        parts.chains = self.load_chains(&m, &edge, front_loose, blocked, sin_rake);

        // 7. Obstacles, bulldozing, payload.
        self.bear(&m, &edge, &contacts, &mut parts);

        self.in_bed = edge.in_bed;
        self.mean_depth = edge.mean_depth;
        self.parts = parts;
        parts.total()
    }

    /// Phase 4: the fibre network tethers what is taken in and pulls some of it back out,
    /// into the trench behind the exit point (not ahead of the edge). `None` without fibres.
    #[inline]
    fn pull_fibres(&mut self, m: &Motion, edge: &EdgeCut, taken_in: f64) -> Option<Vector6<f64>> {
        let fibres = self.fibres.as_mut()?;
        let pull = fibres.step(
            &m.tcp,
            edge.in_bed,
            taken_in,
            edge.mean_depth,
            self.contents.held,
            self.shape.width,
        );
        if pull.volume > 0.0 {
            self.contents.held -= pull.volume;
            self.put_back(pull.at - m.cut_direction * (0.5 * self.shape.length), pull.volume);
        }
        Some(wrench(pull.force, Vector3::zeros()))
    }

    /// Phase 6: force chains build in the dense bed ahead of the push, carrying what the front's
    /// loose resistance (`front_loose`) does not, until they break; they bear on the chip's face
    /// while material flows in and on the blocked mouth once it does not.
    #[inline]
    fn load_chains(
        &mut self,
        m: &Motion,
        edge: &EdgeCut,
        front_loose: f64,
        blocked: f64,
        sin_rake: f64,
    ) -> Vector6<f64> {
        let push = m.path_velocity.try_normalize(1e-9).unwrap_or(m.cut_direction);
        let end = m.displacement_at(&(m.y_axis * (0.5 * self.shape.width)));
        let columns = (self.shape.width * edge.mean_depth / (self.bulk.grain * self.bulk.grain)).max(1.0);
        self.chains.step(
            &ChainInput {
                in_bed: edge.in_bed,
                push,
                advance: m.displacement.dot(&push),
                axis: m.x_axis,
                shear_across: end.dot(&m.y_axis),
                shear_up: end.dot(&m.z_axis),
                capacity: self.bulk.dilatancy * edge.density_ahead * self.bulk.interlock * front_loose,
                columns,
            },
            &mut self.rng,
        );
        let lever = -m.x_axis * (edge.mean_depth / (3.0 * sin_rake)) * (1.0 - blocked)
            + m.z_axis * (0.5 * self.shape.height.min(edge.mean_depth)) * blocked;
        let chain_force = self.chains.force();
        wrench(chain_force, lever.cross(&chain_force))
    }

    /// Phase 7: what bears on the tool besides the cut — the obstacles' contacts summed over
    /// this step, the heap pushed ahead over the bed, and the weight of what the scoop holds.
    #[inline]
    fn bear(&mut self, m: &Motion, edge: &EdgeCut, contacts: &[ContactSum; 2], parts: &mut WrenchParts) {
        for ((obstacle, sum), stick) in self
            .obstacles
            .iter()
            .zip(contacts.iter())
            .zip(self.obstacle_stick.iter_mut())
        {
            if let Some(obstacle) = obstacle {
                let (force, torque) = sum.wrench(obstacle.stiffness(), obstacle.friction(), stick);
                parts.obstacles += wrench(force, torque);
            }
        }
        if edge.in_bed && self.contents.heap > 0.0 {
            // The heap slides over the bed on its internal friction while the front loads it.
            let push = self.bulk.unit_weight * self.contents.heap * self.bulk.tan_friction * self.engagement;
            parts.bulldozing = wrench(-m.cut_direction * push, Vector3::zeros());
        }
        if self.contents.held > 0.0 {
            let weight = Vector3::new(0.0, 0.0, -self.bulk.density * GRAVITY * self.contents.held);
            let arm = m.rotation * Contents::centroid(self.shape.length, self.shape.height);
            parts.payload = wrench(weight, arm.cross(&weight));
        }
    }

    /// Phase 2: the edge samples lower the bed to the edge and meet the cutting force.
    fn cut(&mut self, m: &Motion, rake: f64, near: [bool; 2], contacts: &mut [ContactSum; 2]) -> EdgeCut {
        let sin_rake = rake.sin();
        let factors = self.fee.at(rake);
        // The heap's weight spread over the failure wedge's surface, d (cot α + cot β*) long
        // (or over the heap's own triangular base if that is longer).
        let surcharge = if self.contents.heap > 0.0 {
            let cot_rake = (1.0 - sin_rake * sin_rake).max(0.0).sqrt() / sin_rake;
            let wedge = self.mean_depth * (cot_rake + factors.cot_failure.min(20.0));
            let height = self.contents.heap_height(self.shape.width, self.bulk.tan_repose);
            let base = if height > 0.0 {
                2.0 * self.contents.heap / (self.shape.width * height)
            } else {
                0.0
            };
            let spread = wedge.max(base).max(1e-3);
            self.bulk.unit_weight * self.contents.heap / (self.shape.width * spread)
        } else {
            0.0
        };
        let fibre_strength = self.fibres.as_ref().map_or(0.0, |f| f.cut_strength());
        // The FEE resultant at δ to the blade normal, pushing the blade back and down.
        let cut_unit = -m.z_axis * self.bulk.cos_wall - m.x_axis * self.bulk.sin_wall;
        let cell = self.map.cell_size();
        // The bed ahead deforms elastically before the wedge fails: the load follows the edge's
        // position over ELASTIC_TRAVEL.
        self.engagement =
            (self.engagement + m.displacement.dot(&m.cut_direction) / ELASTIC_TRAVEL).clamp(0.0, 1.0);
        let sample_width = self.plates.edge_sample_width;
        let mut out = EdgeCut::default();
        let (mut depth_sum, mut density_sum, mut depth_max) = (0.0, 0.0, 0.0f64);
        let (mut load, mut moment) = (0.0, Vector3::zeros());
        let any_near = near.iter().any(|&n| n);
        // Along the edge everything is linear in y: the point, the cell ahead of it and its path
        // velocity v̄ + ω̄ × y ŷ.
        let ahead_offset = m.cut_direction * cell;
        let travel_per_y = m.path_omega.cross(&m.y_axis);
        for &y in &self.plates.edge_samples {
            let arm = m.y_axis * y;
            let point = m.tcp + arm;
            if any_near
                && touch(
                    &self.obstacles,
                    near,
                    &point,
                    &arm,
                    || m.displacement_at(&arm),
                    contacts,
                )
            {
                continue;
            }
            let ahead = point + ahead_offset;
            let Some(ahead_index) = self.map.index(ahead.x, ahead.y) else {
                continue;
            };
            let depth = (self.map.height_of(ahead_index) - point.z).max(0.0);
            if let Some(index) = self.map.index(point.x, point.y) {
                out.volume += self.map.lower_to(index, point.z);
            }
            if depth <= 0.0 {
                continue;
            }
            depth_sum += depth;
            depth_max = depth_max.max(depth);
            density_sum += depth * self.map.intact_density(ahead_index, point.z + 0.5 * depth);
            let unloaded = cutting_force(
                &factors,
                sample_width,
                depth,
                self.bulk.unit_weight,
                self.bulk.cohesion,
                0.0,
            );
            let fee = unloaded + sample_width * surcharge * depth * factors.n_surcharge;
            // The wedge fails under the edge's horizontal advance; its share of the edge's path
            // scales the force (a closing rotation lifts the edge more than it advances it).
            let travel = m.path_velocity + travel_per_y * y;
            let advance = travel.dot(&m.cut_direction);
            if !(advance > 0.0) || !(self.engagement > 0.0) {
                continue;
            }
            let ramp = self.engagement * (advance / travel.norm());
            // Every sample's force points along `cut_unit`: sum the magnitudes and their levers,
            // and make the sum one force at its centroid.
            let magnitude = fee * ramp;
            let lever = arm - m.x_axis * (depth / (3.0 * sin_rake));
            load += magnitude;
            moment += lever * magnitude;
            // The fibre network is torn across the whole front below the surface.
            out.tear += fibre_strength * sample_width * depth * ramp;
        }
        if load > 0.0 {
            out.force = dissipative(cut_unit * load, &m.path_velocity);
            out.torque = (moment / load).cross(&out.force);
        }
        let samples = self.plates.edge_samples.len().max(1) as f64;
        out.mean_depth = depth_sum / samples;
        // In the bed: bed ahead of the edge, or — an edge stalled or backing off in its own cut
        // has none ahead — the bed beside it still above it.
        let buried = || {
            self.map
                .overburden_around(m.tcp.x, m.tcp.y, 0.5 * self.shape.width + 2.0 * cell)
                .is_some_and(|h| h > m.tcp.z)
        };
        out.in_bed = depth_max > 0.0 || buried();
        out.density_ahead = if depth_sum > 0.0 {
            density_sum / depth_sum
        } else {
            0.0
        };
        out
    }

    /// Phase 3: what the cut does — into the scoop, ahead as spoil, spilled — and the arch.
    /// Returns the scoop's room in its present attitude (m³) and what it took in this step.
    fn take_in(&mut self, m: &Motion, edge: &EdgeCut) -> (f64, f64) {
        let upright = m.z_axis.z > 0.0;
        let front = if edge.in_bed {
            1.0
        } else {
            front_share(
                (-m.x_axis.z).clamp(-1.0, 1.0).asin(),
                self.bulk.repose,
                self.shape.length,
                self.shape.held_height,
            )
        };
        let side = if m.y_axis.z.abs() <= self.bulk.sin_repose {
            1.0
        } else {
            side_share(
                m.y_axis.z.clamp(-1.0, 1.0).asin(),
                self.bulk.repose,
                self.shape.width,
                self.shape.held_height,
            )
        };
        let capacity = if upright {
            self.shape.capacity * front * side
        } else {
            0.0
        };
        let held_before = self.contents.held;
        if self.mouth.arched() {
            self.contents.heap += edge.volume.max(0.0);
        } else {
            self.contents.receive(edge.volume, capacity);
        }
        let taken_in = self.contents.held - held_before;
        let end = m.displacement_at(&(m.y_axis * (0.5 * self.shape.width)));
        self.mouth.step(
            &MouthInput {
                in_bed: edge.in_bed,
                inflow: taken_in,
                advance: m.displacement.dot(&m.cut_direction),
                span: m.y_axis,
                shear_across: end.dot(&m.y_axis),
                opening: self.shape.width.min(edge.mean_depth),
            },
            &mut self.rng,
        );
        if !edge.in_bed && self.contents.heap > 0.0 {
            // The scoop has left the bed: the heap stays where it was pushed, ahead of the edge.
            let heap = std::mem::take(&mut self.contents.heap);
            self.put_back(m.tcp + m.cut_direction * HEAP_OFFSET, heap);
        }
        let overflow = self.contents.heap - self.heap_limit;
        if overflow > 0.0 {
            // A heap higher than the scoop's sides runs around them into windrows beside the cut.
            self.contents.heap = self.heap_limit;
            self.windrow += overflow;
            if self.windrow >= WINDROW_BATCH {
                let batch = std::mem::take(&mut self.windrow);
                let sideways =
                    Vector3::z().cross(&m.cut_direction) * (0.5 * self.shape.width + WINDROW_OFFSET);
                for side in [m.tcp + sideways, m.tcp - sideways] {
                    let landed =
                        self.map
                            .deposit(side.x, side.y, 0.5 * batch, 0.5 * batch, self.bulk.tan_repose);
                    self.returned += landed;
                    self.lost += 0.5 * batch - landed;
                }
            }
        }
        let spilled = self.contents.spill_above(capacity);
        if spilled > 0.0 {
            let rim = if front <= side || !upright {
                m.tcp
            } else {
                let lower_side = if m.y_axis.z < 0.0 { 1.0 } else { -1.0 };
                m.tcp
                    + m.rotation
                        * Vector3::new(
                            -0.5 * self.shape.length,
                            lower_side * 0.5 * self.shape.width,
                            self.shape.height,
                        )
            };
            self.put_back(rim, spilled);
        }
        (capacity, taken_in)
    }

    /// Phase 5: RFT and wall friction on every element below the bed, the load's faces as far
    /// as `blocked` (the mouth) and `fill` (the lid) make them faces; plates loosen what they
    /// sweep; obstacle contact is gathered in `contacts`.
    fn press(
        &mut self,
        m: &Motion,
        blocked: f64,
        fill: f64,
        near: [bool; 2],
        contacts: &mut [ContactSum; 2],
    ) -> Pressed {
        let mut out = Pressed::default();
        let (mut steel_force, mut steel_torque) = (Vector3::zeros(), Vector3::zeros());
        let (mut face_force, mut face_torque) = (Vector3::zeros(), Vector3::zeros());
        let has_obstacles = self.obstacles.iter().any(Option::is_some);
        let bed_top = self.map.top();
        let cell = self.map.cell_size();
        let heap_height = self.contents.heap_height(self.shape.width, self.bulk.tan_repose);
        // The bed a scoop's size away around its middle: what a bearing failure under a floor or
        // a lid must lift.
        let middle = m.tcp - m.x_axis * (0.5 * self.shape.length);
        let overburden = self.map.overburden_around(
            middle.x,
            middle.y,
            0.5 * (self.shape.width + self.shape.length) + cell,
        );
        let axes = [m.x_axis, m.y_axis, m.z_axis];
        let loose_zeta = self.bed.loose_zeta;
        for (element, state) in self.plates.elements.iter().zip(self.elements.iter_mut()) {
            let weight = match element.plate {
                Plate::Mouth => blocked,
                Plate::Lid => fill,
                _ => 1.0,
            };
            let steel = element.plate.is_steel();
            if !(weight > 0.0) {
                *state = ElementState::default();
                continue;
            }
            let arm = m.rotation * element.position;
            let point = m.tcp + arm;
            if point.z >= bed_top && !(has_obstacles && steel) {
                *state = ElementState::default();
                continue;
            }
            let (axis, sign) = element.normal_axis;
            let outward = axes[axis] * sign;
            let moved = m.displacement_at(&arm);
            state.engagement = (state.engagement + moved.dot(&outward) / ELASTIC_TRAVEL).clamp(0.0, 1.0);
            if steel && has_obstacles {
                touch(&self.obstacles, near, &point, &arm, || moved, contacts);
                if point.z >= bed_top {
                    // Above the highest point of the bed: the obstacle was all it could touch.
                    state.stick = Vector3::zeros();
                    continue;
                }
            }
            // The bed beside the face, one cell out: a side plate feels the uncut bed next to the
            // kerf; a face looking up or down bears on the overburden around the scoop.
            let probe = point + outward * cell;
            let probe_index = self.map.index(probe.x, probe.y);
            let local = probe_index.map(|i| self.map.height_of(i) - point.z);
            let mut depth = match (local, overburden) {
                (Some(local), Some(around)) if outward.z.abs() > 0.5 => local.max(around - point.z),
                (Some(local), _) => local,
                (None, Some(around)) if outward.z.abs() > 0.5 => around - point.z,
                _ => 0.0,
            };
            if element.plate == Plate::Mouth {
                depth += heap_height;
            }
            if !(depth > 0.0) {
                state.stick = Vector3::zeros();
                continue;
            }
            let travel = m.path_velocity_at(&arm);
            let rft = if travel.dot(&outward) > 0.0 {
                let zeta = if steel {
                    self.bed
                        .zeta(probe_index.map_or(0.0, |i| self.map.intact_density(i, point.z)))
                } else {
                    loose_zeta
                };
                self.bed
                    .element_force(&outward, &travel, depth, element.area, zeta)
                    * (state.engagement * weight)
            } else {
                Vector3::zeros()
            };
            if steel {
                // Wall friction: a Dahl stick that slides at STICK_TRAVEL.
                state.stick += moved - outward * moved.dot(&outward);
                state.stick -= outward * outward.dot(&state.stick);
                let travel = state.stick.norm_squared();
                if travel > STICK_TRAVEL * STICK_TRAVEL {
                    state.stick *= STICK_TRAVEL / travel.sqrt();
                }
                let pressure = self.bed.wall_friction_stress(depth) * element.area;
                let force = rft - state.stick * (pressure / STICK_TRAVEL);
                steel_force += force;
                steel_torque += arm.cross(&force);
            } else {
                if element.plate == Plate::Mouth {
                    out.mouth_force += rft.norm();
                }
                face_force += rft;
                face_torque += arm.cross(&rft);
            }
            let moved_on = state
                .loosened_at
                .is_none_or(|[x, y]| (point.x - x).powi(2) + (point.y - y).powi(2) > 0.25 * cell * cell);
            if steel && moved_on && rft != Vector3::zeros() {
                // A face pushing into the bed leaves it sheared loose behind it: the bed the whole
                // face has swept, down to its lowest point (marked each half cell of travel).
                // What lies ahead stays as it was until the face gets there.
                let (span, rise) = (m.rotation * element.half_u, m.rotation * element.half_v);
                let lowest = point.z - span.z.abs() - rise.z.abs();
                let along = if span.norm_squared() >= rise.norm_squared() {
                    span
                } else {
                    rise
                };
                let (a, b) = (point - along, point + along);
                self.map.disturb_segment([a.x, a.y], [b.x, b.y], lowest);
                state.loosened_at = Some([point.x, point.y]);
            }
        }
        out.steel = wrench(steel_force, steel_torque);
        out.faces = wrench(face_force, face_torque);
        out
    }

    /// Which obstacles the scoop at `tcp` may touch this step (the rest need no per-point test).
    #[inline]
    fn obstacles_near(&self, tcp: &Vector3<f64>) -> [bool; 2] {
        self.obstacles
            .map(|o| o.is_some_and(|o| o.may_touch(tcp, self.plates.reach)))
    }

    /// Puts `volume` back on the bed under `at`; what misses the box is lost. Small spills on
    /// one spot are gathered (up to [`FALLING_BATCH`]) and land together on a pile that widens as
    /// it grows.
    fn put_back(&mut self, at: Vector3<f64>, volume: f64) {
        if !(volume > 0.0) {
            return;
        }
        let moved = (at.x - self.falling.spot[0]).hypot(at.y - self.falling.spot[1]);
        if moved > PILE_SPOT_RADIUS {
            self.land_falling();
            self.falling = Falling {
                spot: [at.x, at.y],
                ..Falling::default()
            };
        }
        self.falling.pending += volume;
        if self.falling.pending >= FALLING_BATCH {
            self.land_falling();
        }
    }

    fn land_falling(&mut self) {
        let Falling { spot, pending, pile } = self.falling;
        if pending > 0.0 {
            let pile = pile + pending;
            let landed = self
                .map
                .deposit(spot[0], spot[1], pending, pile, self.bulk.tan_repose);
            self.returned += landed;
            self.lost += pending - landed;
            self.falling = Falling {
                spot,
                pending: 0.0,
                pile,
            };
        }
    }

    /// In-situ (bank) volume the scoop holds now (m³).
    pub fn held_volume(&self) -> f64 {
        self.contents.held
    }

    /// Empties the scoop into a bin outside the box, between the scoops of a job: what it held
    /// leaves the terrain (counted as `dumped`), and the bed stays as the scoops left it. Returns
    /// the bank volume dumped (m³).
    pub fn dump(&mut self) -> f64 {
        let held = self.contents.held;
        self.contents.held = 0.0;
        self.dumped += held;
        held
    }

    /// The highest surface under a level cutting edge `width` wide, centred at (x, y) and lying
    /// across `heading` (what a touch descent meets first); `None` when none of it is over the box.
    pub fn surface_under_edge(&self, x: f64, y: f64, heading: f64, width: f64) -> Option<f64> {
        const SAMPLES: usize = 9;
        let across = (-heading.sin(), heading.cos());
        (0..SAMPLES)
            .filter_map(|k| {
                let s = (k as f64 / (SAMPLES - 1) as f64 - 0.5) * width;
                self.map.height_at(x + s * across.0, y + s * across.1)
            })
            .reduce(f64::max)
    }

    /// Read-only view of the height map (f64 heights, row-major, rows along y).
    pub fn heightmap(&self) -> HeightMapView<'_> {
        self.map.view()
    }

    /// The last step's wrench split by cause.
    pub fn wrench_parts(&self) -> &WrenchParts {
        &self.parts
    }

    /// Whether the cutting edge was in the bed at the last step.
    pub fn edge_in_bed(&self) -> bool {
        self.in_bed
    }

    /// The bed's relative density as prepared for this trial.
    pub fn packing(&self) -> f64 {
        self.packing
    }

    /// Relative density of the bed at world (x, y, z): the trial's packing where the bed is
    /// intact, 0 where it was loosened or deposited; `None` outside the box.
    pub fn density_at(&self, point: &Vector3<f64>) -> Option<f64> {
        self.map
            .index(point.x, point.y)
            .map(|index| self.map.intact_density(index, point.z))
    }

    /// Whether an arch closes the mouth now.
    pub fn mouth_arched(&self) -> bool {
        self.mouth.arched()
    }

    /// The chain force's magnitude now (N).
    pub fn chain_force(&self) -> f64 {
        self.chains.magnitude()
    }

    /// What the model counted so far.
    pub fn counters(&self) -> Counters {
        Counters {
            chain_releases: self.chains.releases(),
            chain_buckles: self.chains.buckles(),
            arches: self.mouth.arches(),
        }
    }

    /// Where the cut volume has gone (O(cells): for tests and end-of-run reports).
    pub fn volume_balance(&self) -> VolumeBalance {
        VolumeBalance {
            removed: self.removed,
            returned: self.returned,
            lost: self.lost,
            dumped: self.dumped,
            held: self.contents.held,
            heaped: self.contents.heap,
            falling: self.falling.pending + self.windrow,
            bed_loss: self.initial_bed_volume - self.map.volume(),
        }
    }
}

/// What the plates and faces gave in one step.
#[derive(Debug, Clone, Copy, Default)]
struct Pressed {
    steel: Vector6<f64>,
    faces: Vector6<f64>,
    /// |RFT| summed over the mouth's elements (N): the blocked front's loose resistance.
    mouth_force: f64,
}
