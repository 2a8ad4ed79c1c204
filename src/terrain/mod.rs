//! The terrain simulator (SPEC §6): a height map over the cell's box, a granular material that
//! pushes back on the scoop's plates, force chains, fibres, buried rigid obstacles and the scoop's
//! contents. It sits behind the simulator backend; the control loop never sees it.
//!
//! # One step ([`TerrainModel::step`]), in order
//! 1. **Kinematics**: the scoop moved from `from` to `to` over `dt`; the TCP velocity and the
//!    angular velocity give every point's velocity (v + ω × r).
//! 2. **Cutting edge** ([`plates`], [`resistance`], [`heightmap`]): samples along the edge lower
//!    the height map to the edge (the swept cut) and meet the FEE cutting force for the depth of
//!    bed just ahead of them, with cohesion, the heap's surcharge and the fibres' tearing stress.
//! 3. **Contents** ([`contents`]): the cut enters the scoop up to the capacity it has in its
//!    attitude; the excess heaps ahead; what exceeds the capacity spills back onto the bed.
//! 4. **Fibres** ([`fibres`]) drag a share back out as the scoop leaves the bed.
//! 5. **Force chains** ([`jamming`]) build with advance, release at random thresholds and break
//!    under reversing shear.
//! 6. **Plates** ([`resistance`], [`obstacles`]): every element below the local bed feels RFT
//!    resistance and wall friction; every element inside a rock or below bedrock is pushed out.
//! 7. **Payload**: the held material's weight.
//!
//! The sum is the wrench the terrain exerts on the tool, [fx, fy, fz, τx, τy, τz] in world axes
//! with torques about the TCP at `to`. Quasi-static cutting of this 10 cm scoop is only ~5–10 N
//! (the FEE, see [`resistance`]); the large loads that stop a UR5e come from chains, bearing, bulldozing and
//! obstacles, which is where the model puts them.

// Guards are written `!(x > 0.0)` on purpose: NaN fails them too.
#![allow(clippy::neg_cmp_op_on_partial_ord, reason = "`!(x > 0.0)` also rejects NaN")]

pub mod contents;
pub mod fibres;
pub mod heightmap;
pub mod jamming;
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
use contents::{Contents, front_share, side_share};
use fibres::FibreNetwork;
use heightmap::HeightMap;
use jamming::{ChainInput, ForceChains};
use nalgebra::{Vector3, Vector6};
use obstacles::{ContactSum, Obstacle};
use plates::Plates;
/// Elastic travel of the bed ahead of the edge before the wedge fails (m) \[est\]: about 1 % strain
/// of a 10 cm failure wedge, the order of the peak-strength strain of loose granular soils.
pub const ELASTIC_TRAVEL: f64 = 1e-3;

use resistance::{
    BedResistance, EarthmovingTable, GRAVITY, MAX_RAKE, MIN_RAKE, REGULARISATION_SPEED, cutting_force,
    dissipative,
};
use spec::Terrain;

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
/// + returned + lost` exactly, and the bed's volume has fallen by `removed − returned`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VolumeBalance {
    /// Cut from the bed by the edge so far (gross).
    pub removed: f64,
    /// Spilled, dragged out or dropped from the heap back onto the bed.
    pub returned: f64,
    /// Fell outside the box.
    pub lost: f64,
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
    /// FEE cutting force on the edge (with cohesion, surcharge and fibre tearing).
    pub cutting: Vector6<f64>,
    /// RFT and wall friction on the plates.
    pub plates: Vector6<f64>,
    /// Force chains.
    pub chains: Vector6<f64>,
    /// The heap shoved ahead of a full scoop.
    pub bulldozing: Vector6<f64>,
    /// Fibre tether.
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
            + self.chains
            + self.bulldozing
            + self.fibres
            + self.obstacles
            + self.payload
    }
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
}

/// Rough surface amplitude as a share of the grain size \[est\].
const ROUGHNESS_PER_GRAIN: f64 = 0.25;
/// Largest roughness amplitude (m) \[est\].
const MAX_ROUGHNESS: f64 = 0.01;
/// Spilled material falling on one spot is gathered up to this volume (m³) before it lands.
const FALLING_BATCH: f64 = 2e-6;
/// Spills within this distance (m) of the last one build the same pile.
const PILE_SPOT_RADIUS: f64 = 0.01;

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

/// All terrain state of one trial; buffers are allocated in [`TerrainModel::new`] only.
#[derive(Debug, Clone)]
pub struct TerrainModel {
    bulk: Bulk,
    shape: ScoopShape,
    map: HeightMap,
    initial_bed_volume: f64,
    plates: Plates,
    bed: BedResistance,
    fee: EarthmovingTable,
    chains: Option<ForceChains>,
    fibres: Option<FibreNetwork>,
    obstacles: [Option<Obstacle>; 2],
    contents: Contents,
    /// Most heap the edge pushes (m³): a prism of the scoop's width and side height at the
    /// repose angle, w H² / (2 tan ψ).
    heap_limit: f64,
    removed: f64,
    returned: f64,
    lost: f64,
    falling: Falling,
    /// Heap overflow not yet landed beside the cut (m³).
    windrow: f64,
    rng: fastrand::Rng,
    parts: WrenchParts,
    in_bed: bool,
    /// Width-averaged cut depth at the last step (m).
    mean_depth: f64,
    /// The TCP's velocity and the scoop's angular velocity averaged over the edge's last
    /// height-map cell of travel (m/s, rad/s): the motion the cutting wedge fails under.
    travel: (Vector3<f64>, Vector3<f64>),
    /// How far the bed ahead of the edge is loaded, 0–1: it grows with the edge's advance over
    /// [`ELASTIC_TRAVEL`] and falls as the edge backs off, so a stalled edge keeps its load.
    engagement: f64,
}

impl TerrainModel {
    /// Builds the bed (seeded roughness), the scoop's elements and the obstacles.
    pub fn new(terrain: &Terrain, cell: &Cell, tool: &Tool, seed: u64) -> Result<Self, TerrainError> {
        let shape = ScoopShape {
            width: tool.width,
            length: tool.length,
            height: tool.side_height,
            capacity: tool.capacity.max(0.0),
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(shape.width) && positive(shape.length) && positive(shape.height)) {
            return Err(TerrainError::Tool {
                width: shape.width,
                length: shape.length,
                height: shape.height,
            });
        }
        let material = &terrain.material;
        let mut rng = fastrand::Rng::with_seed(seed);
        let roughness = (ROUGHNESS_PER_GRAIN * material.grain).clamp(0.0, MAX_ROUGHNESS);
        let map = HeightMap::new(cell, terrain.resolution, roughness, &mut rng)?;
        let footprint_min = [cell.box_min.x, cell.box_min.y];
        let footprint_max = [cell.box_max.x, cell.box_max.y];
        let chains = material.jamming.map(|j| ForceChains::new(j, &mut rng));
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
            },
            shape,
            initial_bed_volume: map.volume(),
            plates: Plates::new(tool, map.cell_size()),
            map,
            bed: BedResistance::new(material),
            fee: EarthmovingTable::new(material),
            chains,
            fibres: material.fibres.map(FibreNetwork::new),
            obstacles: [
                terrain.rock.map(Obstacle::Rock),
                terrain
                    .bedrock
                    .and_then(|b| Obstacle::bedrock(&b, footprint_min, footprint_max)),
            ],
            contents: Contents::default(),
            heap_limit: shape.width * shape.height * shape.height / (2.0 * material.repose.tan().max(0.1)),
            removed: 0.0,
            returned: 0.0,
            lost: 0.0,
            falling: Falling::default(),
            windrow: 0.0,
            rng,
            parts: WrenchParts::default(),
            in_bed: false,
            mean_depth: 0.0,
            travel: (Vector3::zeros(), Vector3::zeros()),
            engagement: 0.0,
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

        // 1. Kinematics.
        let rotation = to.rotation.to_rotation_matrix();
        let axes = rotation.matrix();
        let x_axis: Vector3<f64> = axes.column(0).into();
        let y_axis: Vector3<f64> = axes.column(1).into();
        let z_axis: Vector3<f64> = axes.column(2).into();
        let tcp = to.translation.vector;
        let displacement = tcp - from.translation.vector;
        let velocity = displacement / dt;
        let turn = (to.rotation * from.rotation.inverse()).scaled_axis();
        let omega = turn / dt;
        let cut_direction = {
            let h = Vector3::new(x_axis.x, x_axis.y, 0.0);
            let hv = Vector3::new(velocity.x, velocity.y, 0.0);
            if h.norm() > 1e-6 {
                h.normalize()
            } else if hv.norm() > 1e-9 {
                hv.normalize()
            } else {
                Vector3::x()
            }
        };
        // Rake: the bottom plate's angle to horizontal (the FEE is a horizontal-cutting model).
        let rake = (-x_axis.z).clamp(-1.0, 1.0).asin().clamp(MIN_RAKE, MAX_RAKE);
        let sin_rake = rake.sin();
        let factors = self.fee.at(rake);
        // The heap's weight spread over the failure wedge's surface, d (cot α + cot β*) long
        // (or over the heap's own triangular base if that is longer).
        let surcharge = if self.contents.heap > 0.0 {
            let wedge = self.mean_depth * (1.0 / rake.tan() + 1.0 / factors.failure_angle.max(0.05).tan());
            let height = self.contents.heap_height(self.shape.width, self.bulk.repose);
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
        let cut_unit = -z_axis * self.bulk.cos_wall - x_axis * self.bulk.sin_wall;

        // 2. Cutting edge.
        let cell = self.map.cell_size();
        // The wedge's failure is a quasi-static, rate-independent response to the edge's path,
        // resolved at the map's cell: its direction of advance is the motion averaged over the
        // last cell of travel (an exponential path filter), not one tick's velocity, which
        // carries the arm's tick-scale wobble of a few tens of µm.
        let edge_travel = displacement.norm() + turn.norm() * 0.5 * self.shape.width;
        let keep = (-edge_travel / cell).exp();
        self.travel.0 = self.travel.0 * keep + velocity * (1.0 - keep);
        self.travel.1 = self.travel.1 * keep + omega * (1.0 - keep);
        let (travel_velocity, travel_omega) = self.travel;
        // The bed ahead deforms elastically before the wedge fails: the load follows the edge's
        // position over ELASTIC_TRAVEL (a stiff spring), not its velocity. A velocity switch
        // (full force when advancing, none at rest) would be a damper of F / (1 mm/s) ≈ 3·10⁴
        // N·s/m, far beyond what the explicit 2 ms loop integrates stably (B + c < 2M/dt).
        self.engagement =
            (self.engagement + displacement.dot(&cut_direction) / ELASTIC_TRAVEL).clamp(0.0, 1.0);
        let sample_width = self.plates.edge_sample_width;
        let mut cut_volume = 0.0;
        let (mut depth_sum, mut depth_max, mut quasi_static) = (0.0, 0.0f64, 0.0);
        let (mut cut_force, mut cut_torque) = (Vector3::zeros(), Vector3::zeros());
        let mut contacts = [ContactSum::default(); 2];
        for &y in &self.plates.edge_samples {
            let arm = y_axis * y;
            let point = tcp + arm;
            let point_velocity = velocity + omega.cross(&arm);
            let ahead = point + cut_direction * cell;
            let depth = self
                .map
                .height_at(ahead.x, ahead.y)
                .map_or(0.0, |h| (h - point.z).max(0.0));
            if let Some(index) = self.map.index(point.x, point.y) {
                cut_volume += self.map.lower_to(index, point.z);
            }
            for (obstacle, sum) in self.obstacles.iter().zip(contacts.iter_mut()) {
                if let Some((penetration, normal)) = obstacle.as_ref().and_then(|o| o.penetration(&point)) {
                    sum.add(penetration, &normal, &arm, &point_velocity);
                }
            }
            if depth <= 0.0 {
                continue;
            }
            depth_sum += depth;
            depth_max = depth_max.max(depth);
            // The chains' reference is the cut at this depth without the heap's surcharge.
            let unloaded = cutting_force(
                &factors,
                sample_width,
                depth,
                self.bulk.unit_weight,
                self.bulk.cohesion,
                0.0,
            );
            quasi_static += unloaded;
            let fee = unloaded + sample_width * surcharge * depth * factors.n_surcharge;
            // The wedge fails under the edge's horizontal advance; its share of the edge's travel
            // scales the force (a closing rotation lifts the edge more than it advances it).
            // The share comes from the travel over the last cell; the engagement carries the
            // load through a stall and releases it as the edge backs off the face.
            let travel = travel_velocity + travel_omega.cross(&arm);
            let advance = travel.dot(&cut_direction);
            if !(advance > 0.0) || !(self.engagement > 0.0) {
                continue;
            }
            let ramp = self.engagement * (advance / travel.norm());
            let tearing = fibre_strength * sample_width * depth / sin_rake;
            let force = dissipative(cut_unit * ((fee + tearing) * ramp), &travel);
            let lever = arm - x_axis * (depth / (3.0 * sin_rake));
            cut_force += force;
            cut_torque += lever.cross(&force);
        }
        parts.cutting = wrench(cut_force, cut_torque);
        let samples = self.plates.edge_samples.len().max(1) as f64;
        let mean_depth = depth_sum / samples;
        let in_bed = depth_max > 0.0;
        self.removed += cut_volume;

        // 3. Contents.
        let upright = z_axis.z > 0.0;
        let front = if in_bed {
            1.0
        } else {
            front_share(
                (-x_axis.z).clamp(-1.0, 1.0).asin(),
                self.bulk.repose,
                self.shape.length,
                self.shape.height,
            )
        };
        let side = if y_axis.z.abs() <= self.bulk.sin_repose {
            1.0
        } else {
            side_share(
                y_axis.z.clamp(-1.0, 1.0).asin(),
                self.bulk.repose,
                self.shape.width,
                self.shape.height,
            )
        };
        let capacity = if upright {
            self.shape.capacity * front * side
        } else {
            0.0
        };
        let held_before = self.contents.held;
        self.contents.receive(cut_volume, capacity);
        let taken_in = self.contents.held - held_before;
        if !in_bed && self.contents.heap > 0.0 {
            // The scoop has left the bed: the heap stays where it was pushed, ahead of the edge.
            let heap = std::mem::take(&mut self.contents.heap);
            self.put_back(tcp + cut_direction * HEAP_OFFSET, heap);
        }
        let overflow = self.contents.heap - self.heap_limit;
        if overflow > 0.0 {
            // A heap higher than the scoop's sides runs around them into windrows beside the cut.
            self.contents.heap = self.heap_limit;
            self.windrow += overflow;
            if self.windrow >= WINDROW_BATCH {
                let batch = std::mem::take(&mut self.windrow);
                let sideways = Vector3::z().cross(&cut_direction) * (0.5 * self.shape.width + WINDROW_OFFSET);
                for side in [tcp + sideways, tcp - sideways] {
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
                tcp
            } else {
                let lower_side = if y_axis.z < 0.0 { 1.0 } else { -1.0 };
                tcp + rotation
                    * Vector3::new(
                        -0.5 * self.shape.length,
                        lower_side * 0.5 * self.shape.width,
                        self.shape.height,
                    )
            };
            self.put_back(rim, spilled);
        }

        // 4. Fibres.
        if let Some(fibres) = self.fibres.as_mut() {
            let pull = fibres.step(
                &tcp,
                in_bed,
                taken_in,
                mean_depth,
                self.contents.held,
                self.shape.width,
            );
            if pull.volume > 0.0 {
                // Dragged back into the trench behind the exit point, not ahead of the edge.
                self.contents.held -= pull.volume;
                self.put_back(pull.at - cut_direction * (0.5 * self.shape.length), pull.volume);
            }
            parts.fibres = wrench(pull.force, Vector3::zeros());
        }

        // 5. Force chains, acting where the cut face's resultant acts.
        let cut_lever = -x_axis * (mean_depth / (3.0 * sin_rake));
        if let Some(chains) = self.chains.as_mut() {
            let sideways = Vector3::z().cross(&cut_direction);
            let input = ChainInput {
                in_bed,
                advance: displacement.dot(&cut_direction),
                lateral_shear: turn.z * 0.5 * self.shape.length + displacement.dot(&sideways),
                roll_shear: turn.dot(&x_axis) * 0.5 * self.shape.width,
                quasi_static,
            };
            chains.step(&input, &cut_direction, &mut self.rng);
            let force = chains.force();
            parts.chains = wrench(force, cut_lever.cross(&force));
        }

        // Bulldozing: the heap slides over the bed on its internal friction while the scoop
        // advances.
        let advance_speed = travel_velocity.dot(&cut_direction);
        if in_bed && self.contents.heap > 0.0 && advance_speed > 0.0 {
            let push = self.bulk.unit_weight * self.contents.heap * self.bulk.tan_friction;
            let force = -cut_direction * (push * (advance_speed / REGULARISATION_SPEED).min(1.0));
            parts.bulldozing = wrench(force, Vector3::zeros());
        }

        // 6. Plates: RFT and wall friction below the local bed; obstacle contact.
        let (mut plate_force, mut plate_torque) = (Vector3::zeros(), Vector3::zeros());
        let has_obstacles = self.obstacles.iter().any(Option::is_some);
        let bed_top = self.map.top();
        for element in &self.plates.elements {
            let arm = rotation * element.position;
            let point = tcp + arm;
            if point.z >= bed_top && !has_obstacles {
                continue;
            }
            let outward = rotation * element.outward;
            // The bed beside the face, one cell out: a side plate feels the uncut bed next to
            // the trench, the floor the trench below it.
            let probe = point + outward * cell;
            let surface = self.map.height_at(probe.x, probe.y);
            let submerged = surface.is_some_and(|h| h > point.z);
            if !submerged && !has_obstacles {
                continue;
            }
            let point_velocity = velocity + omega.cross(&arm);
            if let Some(surface) = surface {
                let depth = surface - point.z;
                if depth > 0.0 {
                    // As for the cut: the bed answers the element's travel over the last cell,
                    // not one tick's velocity, whose tick-scale wobble would flip the leading-face
                    // test and the friction direction every period.
                    // The result is still projected on the present motion, so it never does
                    // positive work even where the two differ (a swivel's reversal).
                    let travel = travel_velocity + travel_omega.cross(&arm);
                    let force = dissipative(
                        self.bed.element_force(&outward, &travel, depth, element.area),
                        &point_velocity,
                    );
                    plate_force += force;
                    plate_torque += arm.cross(&force);
                }
            }
            for (obstacle, sum) in self.obstacles.iter().zip(contacts.iter_mut()) {
                if let Some((penetration, normal)) = obstacle.as_ref().and_then(|o| o.penetration(&point)) {
                    sum.add(penetration, &normal, &arm, &point_velocity);
                }
            }
        }
        parts.plates = wrench(plate_force, plate_torque);
        for (obstacle, sum) in self.obstacles.iter().zip(contacts.iter()) {
            if let Some(obstacle) = obstacle {
                let (force, torque) = sum.wrench(obstacle.stiffness());
                parts.obstacles += wrench(force, torque);
            }
        }

        // 7. Payload.
        if self.contents.held > 0.0 {
            let weight = Vector3::new(0.0, 0.0, -self.bulk.density * GRAVITY * self.contents.held);
            let arm = rotation * Contents::centroid(self.shape.length, self.shape.height);
            parts.payload = wrench(weight, arm.cross(&weight));
        }

        self.in_bed = in_bed;
        self.mean_depth = mean_depth;
        self.parts = parts;
        parts.total()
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

    /// Where the cut volume has gone (O(cells): for tests and end-of-run reports).
    pub fn volume_balance(&self) -> VolumeBalance {
        VolumeBalance {
            removed: self.removed,
            returned: self.returned,
            lost: self.lost,
            held: self.contents.held,
            heaped: self.contents.heap,
            falling: self.falling.pending + self.windrow,
            bed_loss: self.initial_bed_volume - self.map.volume(),
        }
    }
}
