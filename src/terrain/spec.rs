//! The resolved terrain: what the checker reads out of a `terrain` item (SPEC §4.4, §6) and the
//! simulator builds its height map, material model and buried obstacles from. Plain SI data, every
//! range already checked; the sources of the stdlib's values are cited in `stdlib/terrains.dig`.

use nalgebra::{Vector2, Vector3};

/// A material with its hidden obstacles: everything one simulated trial needs besides the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    pub name: String,
    pub material: Material,
    /// Height-map cell size (m); 5 mm or finer.
    pub resolution: f64,
    /// A buried rigid stone, if any.
    pub rock: Option<Rock>,
    /// A buried rigid plane across the box's width, if any.
    pub bedrock: Option<Bedrock>,
}

/// Bulk properties of a granular (or fibrous) medium.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// In-situ (bank) bulk density ρ (kg/m³).
    pub density: f64,
    /// Internal friction angle φ (rad).
    pub friction: f64,
    /// Soil–steel friction angle δ (rad).
    pub wall_friction: f64,
    /// Cohesion c (Pa).
    pub cohesion: f64,
    /// Mean grain size d₅₀ (m).
    pub grain: f64,
    /// Angle of repose ψ (rad): the steepest slope a free surface holds, in the scoop and on the bed.
    pub repose: f64,
    /// RFT scale ζ (N/m³): the pressure gradient under a horizontal plate pushed straight down.
    pub penetration: f64,
    /// Force chains of coarse media (`off` for fine ones).
    pub jamming: Option<Jamming>,
    /// Interlocking fibres (mulch), `off` for loose grains.
    pub fibres: Option<Fibres>,
}

/// Force chains that build under monotone advance and release stochastically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jamming {
    /// How fast the chain force builds per metre of monotone advance of the cutting edge (N/m).
    pub stiffness: f64,
    /// Mean release threshold as a multiple of the quasi-static cutting force at the current depth.
    pub strength: f64,
    /// Coefficient of variation of the release threshold (ratio).
    pub scatter: f64,
    /// Mean share of the chain force a release drops (ratio).
    pub drop: f64,
    /// Reversed shear travel that breaks the chains entirely (m), a few grain diameters.
    pub reversal: f64,
}

/// The fibre network of mulch: it resists cutting and drags material back out of the scoop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fibres {
    /// Apparent cohesion of the network on the cut face (Pa).
    pub strength: f64,
    /// Share of what the scoop takes in that the fibres pull back out as it leaves the bed (ratio).
    pub pullback: f64,
    /// Fibre length (m): how far the scoop moves before a tether to the bed breaks.
    pub reach: f64,
}

/// A rigid sphere below the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rock {
    /// Centre in world coordinates (m).
    pub center: Vector3<f64>,
    pub radius: f64,
    /// Contact stiffness (N/m): scoop, wrist and sensor compliance in series.
    pub stiffness: f64,
}

/// A rigid plane across the box's width (y), through two points given as (x, z) in world
/// coordinates; everything below it is rock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bedrock {
    pub from: Vector2<f64>,
    pub to: Vector2<f64>,
    /// Contact stiffness (N/m).
    pub stiffness: f64,
}
