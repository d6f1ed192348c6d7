//! A garment layer as a tube around a vertical axis: rows of heights (top to bottom) times
//! `columns` angles θ_j = 2πj/N (j = 0 at the front centre, N/4 her left side, N/2 the
//! centre back, 3N/4 her right side), with a radius per grid point. Each horizontal ring is
//! a star-shaped curve around the axis through (0, z_c).
//!
//! The radius starts from the body's convex section (see `section`) plus the design's ease
//! and is then pushed out wherever the skin comes closer than the clearance (exact closest
//! point and generalized winding number against the whole body, arms included). Every
//! operation keeps r(θ_j) = r(θ_{N−j}), so the garment is mirror symmetric under x → −x.

use glam::{DVec2, DVec3};

use crate::body::Body;
use crate::section::{convex_hull, direction, radial, section_points};

#[derive(Clone, Debug)]
pub struct Tube {
    pub center: DVec2,
    pub columns: usize,
    pub heights: Vec<f64>,
    /// radius[row][column], metres.
    pub radius: Vec<Vec<f64>>,
}

/// Heights from `top` to `bottom` with spacing at most `step`; both ends included.
pub fn heights(top: f64, bottom: f64, step: f64) -> Vec<f64> {
    let n = ((top - bottom) / step).ceil().max(1.0) as usize;
    (0..=n).map(|i| top + (bottom - top) * i as f64 / n as f64).collect()
}

impl Tube {
    pub fn theta(&self, column: usize) -> f64 {
        std::f64::consts::TAU * (column % self.columns) as f64 / self.columns as f64
    }

    pub fn position(&self, row: usize, column: usize) -> DVec3 {
        let c = column % self.columns;
        let d = direction(self.theta(c));
        let r = self.radius[row][c];
        DVec3::new(self.center.x + d.x * r, self.heights[row], self.center.y + d.y * r)
    }

    /// Makes r(θ_j) = r(θ_{N−j}) by taking the larger of the two.
    pub fn symmetrise(&mut self) {
        let n = self.columns;
        for ring in &mut self.radius {
            for j in 1..n / 2 {
                let m = ring[j].max(ring[n - j]);
                ring[j] = m;
                ring[n - j] = m;
            }
        }
    }

    /// Pushes every grid point at least `clearance` outside the body (a few passes, each
    /// moving a point outward radially by its missing clearance).
    pub fn push_out(&mut self, body: &Body, clearance: f64) {
        for _ in 0..12 {
            let mut moved = false;
            for row in 0..self.heights.len() {
                for column in 0..self.columns {
                    let (d, inside) = body.clearance(self.position(row, column));
                    let signed = if inside { -d } else { d };
                    if signed < clearance {
                        self.radius[row][column] += clearance - signed + 0.0005;
                        moved = true;
                    }
                }
            }
            self.symmetrise();
            if !moved {
                break;
            }
        }
    }
}

/// The axis position z_c: the mean of the body sections' z mid-ranges over `heights`.
pub fn axis_center(body: &Body, heights: &[f64]) -> DVec2 {
    let mids: Vec<f64> = heights
        .iter()
        .filter_map(|&h| {
            let points = section_points(body, h, true, &|_| true);
            let lo = points.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
            let hi = points.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
            (lo.is_finite() && hi.is_finite()).then_some(0.5 * (lo + hi))
        })
        .collect();
    let z = if mids.is_empty() { 0.0 } else { mids.iter().sum::<f64>() / mids.len() as f64 };
    DVec2::new(0.0, z)
}

/// The body's hull radius at every grid point (arms left out), symmetrised; `None` where
/// a section does not contain the axis.
pub fn body_radius(body: &Body, center: DVec2, heights: &[f64], columns: usize) -> Option<Vec<Vec<f64>>> {
    let mut radius = Vec::with_capacity(heights.len());
    for &h in heights {
        let hull = convex_hull(section_points(body, h, true, &|_| true));
        let mut ring = Vec::with_capacity(columns);
        for j in 0..columns {
            ring.push(radial(&hull, center, std::f64::consts::TAU * j as f64 / columns as f64)?);
        }
        for j in 1..columns / 2 {
            let m = ring[j].max(ring[columns - j]);
            ring[j] = m;
            ring[columns - j] = m;
        }
        radius.push(ring);
    }
    Some(radius)
}
