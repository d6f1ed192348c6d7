//! Horizontal body sections as star-shaped radial functions.
//!
//! The body is cut by the plane y = h (every triangle straddling it gives a segment); the
//! convex hull of the segments' end points in the (x, z) plane is what a garment hanging
//! at that height drapes over (it bridges the spine groove, the gap under the bust and the
//! gap between the legs). The hull is then read as a radius r(θ) around a vertical axis
//! through (0, z_c), with θ measured from +Z (front) towards +X (her left):
//! direction(θ) = (sin θ, cos θ). Mirror symmetry x → −x maps θ → −θ.

use glam::DVec2;

use crate::body::Body;

/// The points where the plane y = h cuts the body's triangles (x, z); arm triangles
/// skipped when `without_arms`; `keep` filters the points (e.g. one leg).
pub fn section_points(body: &Body, h: f64, without_arms: bool, keep: &dyn Fn(DVec2) -> bool) -> Vec<DVec2> {
    let mut points = Vec::new();
    for (t, tri) in body.bvh.triangles.iter().enumerate() {
        if without_arms && body.arm_triangle[t] {
            continue;
        }
        let p = tri.map(|v| body.bvh.positions[v as usize]);
        for (a, b) in [(p[0], p[1]), (p[1], p[2]), (p[2], p[0])] {
            if (a.y - h) * (b.y - h) < 0.0 {
                let s = (h - a.y) / (b.y - a.y);
                let q = a + (b - a) * s;
                let q2 = DVec2::new(q.x, q.z);
                if keep(q2) {
                    points.push(q2);
                }
            }
        }
    }
    points
}

/// Convex hull (Andrew's monotone chain), counter-clockwise in (x, z).
pub fn convex_hull(mut points: Vec<DVec2>) -> Vec<DVec2> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * points.len());
    for &p in points.iter() {
        while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower = hull.len() + 1;
    for &p in points.iter().rev().skip(1) {
        while hull.len() >= lower && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
    hull
}

/// The direction of angle θ in the (x, z) plane.
pub fn direction(theta: f64) -> DVec2 {
    DVec2::new(theta.sin(), theta.cos())
}

/// Radius of a convex polygon seen from `center` along direction(θ); `None` if the
/// center is outside or the polygon is empty.
pub fn radial(hull: &[DVec2], center: DVec2, theta: f64) -> Option<f64> {
    let d = direction(theta);
    let mut best: Option<f64> = None;
    for i in 0..hull.len() {
        let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
        let e = b - a;
        let denom = d.perp_dot(e);
        if denom.abs() < 1e-15 {
            continue;
        }
        let w = a - center;
        let t = w.perp_dot(e) / denom;
        let s = w.perp_dot(d) / denom;
        if t > 0.0 && (-1e-9..=1.0 + 1e-9).contains(&s) {
            best = Some(best.map_or(t, |b: f64| b.max(t)));
        }
    }
    best
}
