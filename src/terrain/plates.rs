//! The scoop as the terrain sees it: its bottom, side and back plates cut into a few area
//! elements, plus sample points along the cutting edge, plus two faces that exist only through
//! what the scoop holds: the **mouth** (the open front, x = 0) that meets the bed as a face when
//! the scoop is full or an arch blocks it, and the **lid** (the open top, z = H) that the load
//! pushes against the overburden when a filled scoop turns or lifts through the bed. Built once
//! in [`super::TerrainModel::new`]; every step transforms them to the world and asks the height
//! map how deep each one is. Element counts are capped so one step stays within its budget:
//! about 2.5 cm elements, the resistance being linear in depth over an element.

use crate::routine::Tool;
use nalgebra::Vector3;

/// Element size the plates are cut into (m) [est: coarse enough for the time budget — the
/// elements are most of a step's work — fine enough that a 5 cm stone or a side's sweep is felt
/// by more than one element; the stress is linear in depth over an element, so its centre's depth
/// gives its force exactly on a flat bed].
const ELEMENT_SIZE: f64 = 0.04;
/// Upper bounds on the element grid per plate side, whatever the tool's size.
const MAX_ALONG: usize = 8;
const MAX_ACROSS: usize = 6;
/// Most edge samples (a 10 cm edge at 1 mm cells needs 101).
pub const MAX_EDGE_SAMPLES: usize = 160;

/// Which plate an element belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plate {
    Bottom,
    Side,
    Back,
    /// The open front, a face only while blocked.
    Mouth,
    /// The open top, a face only as far as the scoop is filled.
    Lid,
}

impl Plate {
    /// A plate of steel (as opposed to a face of the load).
    pub fn is_steel(self) -> bool {
        matches!(self, Plate::Bottom | Plate::Side | Plate::Back)
    }
}

/// One flat piece of a plate, in the scoop frame.
#[derive(Debug, Clone, Copy)]
pub struct Element {
    /// Centre (m, scoop frame).
    pub position: Vector3<f64>,
    /// Unit normal of the face toward the bed (away from the scoop's inside).
    pub outward: Vector3<f64>,
    /// The same normal as a signed scoop axis (0 x̂, 1 ŷ, 2 ẑ): in the world it is that column
    /// of the scoop's rotation, with no product to compute.
    pub normal_axis: (usize, f64),
    /// Half the element's extent along its two in-plane directions (m, scoop frame).
    pub half_u: Vector3<f64>,
    pub half_v: Vector3<f64>,
    /// Area (m²).
    pub area: f64,
    pub plate: Plate,
}

/// The scoop's elements and its edge samples.
#[derive(Debug, Clone)]
pub struct Plates {
    pub elements: Vec<Element>,
    /// y of each edge sample along the cutting edge (x = 0, z = 0), spaced at most one
    /// height-map cell (a cell crossed diagonally by a yawed edge may be cut a step late).
    pub edge_samples: Vec<f64>,
    /// The farthest element centre or edge sample from the TCP (m): the sphere about the TCP
    /// that holds every point the terrain tests against an obstacle.
    pub reach: f64,
    /// Width each edge sample stands for (m).
    pub edge_sample_width: f64,
}

fn divisions(extent: f64, max: usize) -> usize {
    ((extent / ELEMENT_SIZE).round() as usize).clamp(1, max)
}

impl Plates {
    /// Cuts the tool's plates (checked positive dimensions) into elements; `cell` is the height
    /// map's cell size, which sets the edge-sample spacing.
    pub fn new(tool: &Tool, cell: f64) -> Self {
        let (length, width, height) = (tool.length, tool.width, tool.side_height);
        let mut elements = Vec::new();
        let mut grid = |plate: Plate,
                        outward: Vector3<f64>,
                        corner: Vector3<f64>,
                        u: Vector3<f64>,
                        v: Vector3<f64>,
                        (nu, nv): (usize, usize)| {
            let area = u.norm() * v.norm() / (nu * nv) as f64;
            let axis = (0..3)
                .max_by(|&a, &b| outward[a].abs().total_cmp(&outward[b].abs()))
                .unwrap_or(2);
            let normal_axis = (axis, outward[axis].signum());
            for i in 0..nu {
                for j in 0..nv {
                    let a = (i as f64 + 0.5) / nu as f64;
                    let b = (j as f64 + 0.5) / nv as f64;
                    elements.push(Element {
                        position: corner + u * a + v * b,
                        outward,
                        normal_axis,
                        half_u: u / (2 * nu) as f64,
                        half_v: v / (2 * nv) as f64,
                        area,
                        plate,
                    });
                }
            }
        };
        let along = divisions(length, MAX_ALONG);
        let across = divisions(width, MAX_ACROSS);
        let up = divisions(height, MAX_ACROSS).min(3);
        grid(
            Plate::Bottom,
            -Vector3::z(),
            Vector3::new(-length, -width / 2.0, 0.0),
            Vector3::new(length, 0.0, 0.0),
            Vector3::new(0.0, width, 0.0),
            (along, across),
        );
        for side in [-1.0, 1.0] {
            grid(
                Plate::Side,
                Vector3::y() * side,
                Vector3::new(-length, side * width / 2.0, 0.0),
                Vector3::new(length, 0.0, 0.0),
                Vector3::new(0.0, 0.0, height),
                (along, up),
            );
        }
        grid(
            Plate::Back,
            -Vector3::x(),
            Vector3::new(-length, -width / 2.0, 0.0),
            Vector3::new(0.0, width, 0.0),
            Vector3::new(0.0, 0.0, height),
            (across, up),
        );
        grid(
            Plate::Mouth,
            Vector3::x(),
            Vector3::new(0.0, -width / 2.0, 0.0),
            Vector3::new(0.0, width, 0.0),
            Vector3::new(0.0, 0.0, height),
            (across, up),
        );
        grid(
            Plate::Lid,
            Vector3::z(),
            Vector3::new(-length, -width / 2.0, height),
            Vector3::new(length, 0.0, 0.0),
            Vector3::new(0.0, width, 0.0),
            (along, across),
        );
        let samples = ((width / cell - 1e-9).ceil() as usize + 1).clamp(2, MAX_EDGE_SAMPLES);
        let edge_samples: Vec<f64> = (0..samples)
            .map(|k| -width / 2.0 + width * k as f64 / (samples - 1) as f64)
            .collect();
        let reach = elements
            .iter()
            .map(|e| e.position.norm())
            .chain(edge_samples.iter().map(|y: &f64| y.abs()))
            .fold(0.0, f64::max);
        Self {
            elements,
            edge_samples,
            edge_sample_width: width / samples as f64,
            reach,
        }
    }

    /// Total area of one plate (m²).
    pub fn area(&self, plate: Plate) -> f64 {
        self.elements
            .iter()
            .filter(|e| e.plate == plate)
            .map(|e| e.area)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::test_support::scoop;

    /// The elements tile the plates: their areas add up to the plates' areas, and every element
    /// lies on its plate with its normal pointing away from the inside.
    #[test]
    fn elements_tile_the_plates() {
        let tool = scoop();
        let (w, l, h) = (tool.width, tool.length, tool.side_height);
        let plates = Plates::new(&tool, 0.005);
        assert!((plates.area(Plate::Bottom) - l * w).abs() < 1e-12);
        assert!((plates.area(Plate::Side) - 2.0 * l * h).abs() < 1e-12);
        assert!((plates.area(Plate::Back) - w * h).abs() < 1e-12);
        assert!((plates.area(Plate::Mouth) - w * h).abs() < 1e-12);
        assert!((plates.area(Plate::Lid) - l * w).abs() < 1e-12);
        for e in plates.elements.iter().filter(|e| e.plate.is_steel()) {
            // The inside of the scoop is the box x ∈ [−L, 0], |y| ≤ W/2, z ≥ 0: one step along
            // the outward normal leaves it.
            let out = e.position + e.outward * 0.01;
            let inside = out.x >= -l && out.x <= 0.0 && out.y.abs() <= w / 2.0 && out.z >= 0.0;
            assert!(!inside, "{e:?}");
        }
        assert!(plates.elements.len() <= 40, "{} elements", plates.elements.len());
        for e in &plates.elements {
            let (axis, sign) = e.normal_axis;
            assert_eq!(Vector3::ith(axis, sign), e.outward);
        }
    }

    /// Edge samples span the edge at no more than a cell apart.
    #[test]
    fn edge_samples_cover_the_edge() {
        let tool = scoop();
        let plates = Plates::new(&tool, 0.005);
        let y = &plates.edge_samples;
        assert_eq!((y[0], y[y.len() - 1]), (-tool.width / 2.0, tool.width / 2.0));
        assert!(y.windows(2).all(|w| w[1] - w[0] <= 0.005 + 1e-12));
    }

    /// `reach` bounds every point the terrain tests against an obstacle (element centres and
    /// edge samples) and is attained by one of them: a sphere of that radius is the tightest
    /// that holds them all.
    #[test]
    fn the_reach_is_the_farthest_tested_point() {
        let plates = Plates::new(&scoop(), 0.005);
        let distances: Vec<f64> = plates
            .elements
            .iter()
            .map(|e| e.position.norm())
            .chain(plates.edge_samples.iter().map(|y| y.abs()))
            .collect();
        assert!(distances.iter().all(|&d| d <= plates.reach));
        assert!(distances.contains(&plates.reach));
        assert!(
            plates.reach > 0.05,
            "the back plate is 8 cm behind the edge: {}",
            plates.reach
        );
    }
}
