//! What the scoop holds: material inside the scoop is tracked, spills past its repose angle,
//! and is removed from the height map. Volumes are in-situ (bank) volumes throughout —
//! bulking is not modelled, so `held` compares directly with the volume cut from the bed.
//!
//! - **Fill**: what the edge cuts enters the scoop up to the capacity it has in its current
//!   attitude; the rest is pushed ahead as a heap (bulldozing) that surcharges the cutting face
//!   and must itself be shoved over the bed.
//! - **Capacity in an attitude**: the level-full capacity scaled by two 2-D cross-section shares.
//!   Front: the free surface may rise from the open front edge at the repose angle ψ, so with the
//!   edge pitched down by θ the section along the scoop holds `∫₀ᴸ min(H, s·tan(ψ − θ)) ds` of
//!   the L×H it holds level-full — but only once the edge is out of the bed; in the bed the cut
//!   face holds the front shut. Sides: rolled by ρ > ψ, the surface through the lower wall's top
//!   tilts by ρ − ψ against the floor and the W×H section keeps what lies below it. Upside down
//!   (the open side facing down) it holds nothing.
//! - **Spill**: what exceeds the capacity falls out over the lower rim (front edge or side) and
//!   is deposited back on the height map below it; material falling outside the box is lost and
//!   counted. Bed avalanching to the repose angle is not modelled (deposits stay where they land).
//! - **Wall effect**: grains cannot pack against a wall as densely as in the bulk: within half
//!   a grain of the floor, sides and back the packing falls to k_w of the bulk's (de Larrard's
//!   compressible packing model, *Concrete Mixture Proportioning*, 1999: k_w ≈ 0.88 for rounded,
//!   0.73 for crushed aggregate \[src\]; linear in roundness between them \[est\]). A scoop a few
//!   grains deep is mostly such a layer, so it holds less bank volume of a coarse material.
//! - **Weight**: the held material loads the scoop with ρ g V at its centroid.

use nalgebra::Vector3;

/// Packing next to a wall as a share of the bulk's, for crushed (roundness 0) and rounded
/// (roundness 1) grains.
const WALL_PACKING_CRUSHED: f64 = 0.73;
const WALL_PACKING_ROUNDED: f64 = 0.88;

/// Share of its bulk packing a load keeps in an open box `width` × `length` × `height` (m) with
/// a floor, two sides and a back: the wall layer is half a grain (`grain`, m) thick at the
/// walls and half the grain's `thickness` (m) at the floor, where flat grains lie flat.
pub fn wall_packing(width: f64, length: f64, height: f64, grain: f64, thickness: f64, roundness: f64) -> f64 {
    let layer = |depth: f64, span: f64| {
        if span > 0.0 {
            (depth.max(0.0) / span).clamp(0.0, 1.0)
        } else {
            1.0
        }
    };
    let outside = (1.0 - layer(0.5 * thickness, height))
        * (1.0 - layer(grain, width))
        * (1.0 - layer(0.5 * grain, length));
    let wall =
        WALL_PACKING_CRUSHED + (WALL_PACKING_ROUNDED - WALL_PACKING_CRUSHED) * roundness.clamp(0.0, 1.0);
    1.0 - (1.0 - wall) * (1.0 - outside)
}

/// Share of the level-full section the scoop keeps with its edge pitched down by `pitch_down`
/// (rad; negative = edge up) for repose angle `repose` (rad), its floor `length` and back
/// `height` (m).
pub fn front_share(pitch_down: f64, repose: f64, length: f64, height: f64) -> f64 {
    let slope_angle = repose - pitch_down;
    if !(slope_angle > 0.0) || !(length > 0.0) || !(height > 0.0) {
        return 0.0;
    }
    if slope_angle >= std::f64::consts::FRAC_PI_2 {
        return 1.0;
    }
    let slope = slope_angle.tan();
    let rise_length = height / slope;
    let area = if rise_length >= length {
        0.5 * slope * length * length
    } else {
        0.5 * rise_length * height + (length - rise_length) * height
    };
    (area / (length * height)).clamp(0.0, 1.0)
}

/// Share of the W×H cross-section the scoop keeps rolled by `roll` (rad, either sign).
pub fn side_share(roll: f64, repose: f64, width: f64, height: f64) -> f64 {
    let tilt = roll.abs() - repose.max(0.0);
    if !(tilt > 0.0) {
        return 1.0;
    }
    if !(width > 0.0) || !(height > 0.0) || tilt >= std::f64::consts::FRAC_PI_2 {
        return 0.0;
    }
    let slope = tilt.tan();
    let area = if width * slope <= height {
        width * height - 0.5 * width * width * slope
    } else {
        0.5 * height * height / slope
    };
    (area / (width * height)).clamp(0.0, 1.0)
}

/// Where spilled material leaves the scoop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rim {
    Front,
    /// The side wall at +y (true) or −y (false) of the scoop frame.
    Side(bool),
}

/// The scoop's load and the heap it pushes.
#[derive(Debug, Clone, Copy, Default)]
pub struct Contents {
    /// In-situ volume inside the scoop (m³).
    pub held: f64,
    /// In-situ volume heaped ahead of the edge (m³), pushed while the scoop cuts.
    pub heap: f64,
}

impl Contents {
    /// Takes `cut` (m³) in, up to `capacity` (m³); the excess joins the heap.
    pub fn receive(&mut self, cut: f64, capacity: f64) {
        if !(cut > 0.0) {
            return;
        }
        let room = (capacity - self.held).max(0.0);
        let taken = cut.min(room);
        self.held += taken;
        self.heap += cut - taken;
    }

    /// Lets go of everything above `capacity`; returns the spilled volume (m³).
    pub fn spill_above(&mut self, capacity: f64) -> f64 {
        let excess = self.held - capacity.max(0.0);
        if excess > 0.0 {
            self.held -= excess;
            excess
        } else {
            0.0
        }
    }

    /// Height of the heap ahead of a blade of `width` (m): a prism of triangular section at the
    /// repose angle, V = w h² / (2 tan ψ), so h = √(2 V tan ψ / w) \[est\]. Takes tan ψ, which
    /// the terrain computes once.
    pub fn heap_height(&self, width: f64, tan_repose: f64) -> f64 {
        if !(self.heap > 0.0) || !(width > 0.0) {
            return 0.0;
        }
        (2.0 * self.heap * tan_repose.max(0.0) / width).sqrt()
    }

    /// The held material's centroid in the scoop frame (m): mid-floor, a quarter of the way up.
    pub fn centroid(length: f64, height: f64) -> Vector3<f64> {
        Vector3::new(-0.5 * length, 0.0, 0.25 * height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    const REPOSE: f64 = 0.61; // 35°

    /// Level, the open front keeps the section under a repose slope from the edge (about 71 %
    /// for the 15 × 6 cm scoop at 35°); pitched edge-up it keeps more, pitched down past the
    /// repose angle nothing.
    #[test]
    fn front_share_follows_the_repose_slope() {
        let level = front_share(0.0, REPOSE, 0.15, 0.06);
        assert!((level - 0.714).abs() < 0.01, "{level}");
        let edge_up = front_share(-0.52, REPOSE, 0.15, 0.06);
        assert!(edge_up > 0.9 && edge_up < 1.0);
        assert!(front_share(0.5, REPOSE, 0.15, 0.06) < 0.15);
        assert_eq!(front_share(0.7, REPOSE, 0.15, 0.06), 0.0);
        assert_eq!(front_share(-FRAC_PI_2, REPOSE, 0.15, 0.06), 1.0);
    }

    /// Rolled 90°, a full scoop keeps about a fifth (most of it spills); up to the repose angle
    /// it keeps everything.
    #[test]
    fn coarse_grains_pack_a_small_scoop_less_densely() {
        // The paper-sized scoop's load (7 × 8 cm, 2.8 cm deep): 4 mm pebbles lose a few percent,
        // 2.4 cm angular gravel a fifth; the share falls with grain size and with angularity.
        let pebbles = wall_packing(0.07, 0.08, 0.028, 0.004, 0.004, 0.8);
        let gravel = wall_packing(0.07, 0.08, 0.018, 0.024, 0.024, 0.25);
        assert!((0.96..0.99).contains(&pebbles), "{pebbles}");
        assert!((0.75..0.85).contains(&gravel), "{gravel}");
        let rounded = wall_packing(0.07, 0.08, 0.018, 0.024, 0.024, 1.0);
        assert!(rounded > gravel);
        // A box filled only by its wall layer packs at k_w; one far larger than a grain at the bulk.
        let all_wall = wall_packing(0.01, 0.01, 0.01, 0.05, 0.05, 0.0);
        assert!((all_wall - WALL_PACKING_CRUSHED).abs() < 1e-12);
        let fine = wall_packing(1.0, 1.0, 1.0, 1e-4, 1e-4, 0.0);
        assert!(fine > 0.9999);
        // Each wall's layer is a share of its span: a longer, wider or deeper box packs denser.
        let longer = wall_packing(0.07, 0.16, 0.018, 0.024, 0.024, 0.25);
        let wider = wall_packing(0.14, 0.08, 0.018, 0.024, 0.024, 0.25);
        let deeper = wall_packing(0.07, 0.08, 0.036, 0.024, 0.024, 0.25);
        assert!(longer > gravel && wider > gravel && deeper > gravel);
        // A load of no height (a grain as high as the scoop) is all wall layer, never NaN.
        let flat = wall_packing(0.07, 0.08, 0.0, 0.0, 0.0, 1.0);
        assert!((flat - WALL_PACKING_ROUNDED).abs() < 1e-12, "{flat}");
    }

    #[test]
    fn rolling_ninety_degrees_spills_most() {
        assert_eq!(side_share(0.5, REPOSE, 0.10, 0.06), 1.0);
        let rolled = side_share(FRAC_PI_2, REPOSE, 0.10, 0.06);
        assert!(rolled < 0.3 && rolled > 0.1, "{rolled}");
        assert!(side_share(-1.0, REPOSE, 0.10, 0.06) < side_share(0.8, REPOSE, 0.10, 0.06));
    }

    /// Fill stops at capacity and the excess is heaped; spilling lowers the load to a new
    /// capacity and reports what left, so held + heap + spilled = cut.
    #[test]
    fn fill_heap_and_spill_conserve_volume() {
        let mut c = Contents::default();
        c.receive(600e-6, 900e-6);
        c.receive(500e-6, 900e-6);
        assert!((c.held - 900e-6).abs() < 1e-15 && (c.heap - 200e-6).abs() < 1e-15);
        let spilled = c.spill_above(300e-6);
        assert!((spilled - 600e-6).abs() < 1e-15);
        assert!((c.held + c.heap + spilled - 1100e-6).abs() < 1e-15);
        assert!(c.heap_height(0.1, REPOSE.tan()) > 0.0);
    }

    /// The heap is a prism of triangular section at the repose angle across the blade: its
    /// height h gives back its volume, V = w h² / (2 tan ψ); a steeper repose stacks it higher.
    #[test]
    fn the_heap_is_a_prism_at_the_repose_angle() {
        let heap = Contents {
            held: 0.0,
            heap: 100e-6,
        };
        let (width, tan_repose) = (0.07, REPOSE.tan());
        let h = heap.heap_height(width, tan_repose);
        assert!(
            (width * h * h / (2.0 * tan_repose) - 100e-6).abs() < 1e-15,
            "h = {h}"
        );
        assert!(heap.heap_height(width, 1.2 * tan_repose) > h);
        assert_eq!(Contents::default().heap_height(width, tan_repose), 0.0);
    }
}
