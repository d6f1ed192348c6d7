//! The convex hull of points in the plane (Andrew's monotone chain) and its perimeter: a
//! tape measure's girth around a body cross-section (it spans the hollows between the
//! breasts and at the spine, as a tape does).

use glam::DVec2;

/// Hull vertices counter-clockwise, without collinear points.
pub fn convex_hull(points: &[DVec2]) -> Vec<DVec2> {
    let mut sorted: Vec<DVec2> = points.to_vec();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    sorted.dedup();
    if sorted.len() < 3 {
        return sorted;
    }
    let cross = |o: DVec2, a: DVec2, b: DVec2| (a - o).perp_dot(b - o);
    let mut hull: Vec<DVec2> = Vec::with_capacity(2 * sorted.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 { Box::new(sorted.iter()) } else { Box::new(sorted.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// Perimeter of the convex hull of `points`.
pub fn convex_hull_perimeter(points: &[DVec2]) -> f64 {
    let hull = convex_hull(points);
    if hull.len() < 2 {
        return 0.0;
    }
    (0..hull.len()).map(|i| (hull[(i + 1) % hull.len()] - hull[i]).length()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_inner_and_collinear_points() {
        let points = [
            DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(2.0, 2.0),
            DVec2::new(0.0, 2.0), DVec2::new(1.0, 1.0), DVec2::new(0.5, 1.5), DVec2::new(2.0, 2.0),
        ];
        assert_eq!(convex_hull(&points).len(), 4);
        assert!((convex_hull_perimeter(&points) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn a_circle_tends_to_two_pi_r() {
        let points: Vec<DVec2> = (0..1000).map(|i| DVec2::from_angle(i as f64 * std::f64::consts::TAU / 1000.0) * 0.5).collect();
        assert!((convex_hull_perimeter(&points) - std::f64::consts::PI).abs() < 1e-5);
        assert_eq!(convex_hull_perimeter(&points[..1]), 0.0);
    }
}
