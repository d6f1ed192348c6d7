//! Sharp folds of a transferred garment (beyond the paper's measures): interior edges where
//! the two triangles' normals are more than 90° apart but were less than 30° apart on the
//! source garment. A fold that sharp is a crease at the scale of one triangle (the fabric
//! doubling back on itself), which the normal deviation hardly sees (a few small triangles)
//! and the pattern stretch does not see at all (a fold is an isometry), but a render shows as
//! a crumple (docs/decisions/0009-stretch-floor-in-the-shape-term.md).

use glam::Vec3;

use crate::mesh::{triangle_normals_and_areas, triangles_by_edge};

/// Two triangles' normals further apart than this (cos 90°) on the result …
const FOLDED_COS: f64 = 0.0;
/// … and closer than this (cos 30°) on the source.
const FLAT_COS: f64 = 0.866_025_403_784_438_6;

/// Interior edges (shared by exactly two triangles) folded in `result` but not in `source`
/// (same triangles, welded); degenerate triangles are skipped.
pub fn folded_edges(source: &[Vec3], result: &[Vec3], triangles: &[[u32; 3]]) -> usize {
    let normals = |p: &[Vec3]| triangle_normals_and_areas(&p.iter().map(|q| q.as_dvec3()).collect::<Vec<_>>(), triangles).0;
    let (source, result) = (normals(source), normals(result));
    triangles_by_edge(triangles)
        .values()
        .filter(|ts| ts.len() == 2)
        .filter(|ts| {
            let (s, r) = ((source[ts[0]], source[ts[1]]), (result[ts[0]], result[ts[1]]));
            let degenerate = [s.0, s.1, r.0, r.1].iter().any(|n| *n == glam::DVec3::ZERO);
            !degenerate && s.0.dot(s.1) > FLAT_COS && r.0.dot(r.1) < FOLDED_COS
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat n × n sheet of unit squares in the xy-plane.
    fn sheet(n: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let (positions, triangles) = crate::test_support::grid(n, n);
        (positions.iter().map(|p| p.as_vec3()).collect(), triangles)
    }

    #[test]
    fn a_sheet_folded_over_a_line_counts_the_edges_on_the_line_only() {
        let n = 6;
        let (flat, triangles) = sheet(n);
        assert_eq!(folded_edges(&flat, &flat, &triangles), 0);
        // Rigid motion and a gentle bend (60° over the sheet) are not folds.
        let moved: Vec<Vec3> = flat.iter().map(|p| glam::Quat::from_rotation_y(1.0) * *p + Vec3::new(3.0, -2.0, 1.0)).collect();
        assert_eq!(folded_edges(&flat, &moved, &triangles), 0);
        let bent: Vec<Vec3> = flat
            .iter()
            .map(|p| {
                let a = p.x / n as f32 * std::f32::consts::FRAC_PI_3;
                Vec3::new(a.sin() * 6.0, p.y, (1.0 - a.cos()) * 6.0)
            })
            .collect();
        assert_eq!(folded_edges(&flat, &bent, &triangles), 0);
        // Fold the half x > 3 back over x = 3 (almost flat on the other half, 1 mm above):
        // the 6 edges along x = 3 fold, nothing else.
        let folded: Vec<Vec3> = flat.iter().map(|p| if p.x > 3.0 { Vec3::new(6.0 - p.x, p.y, 0.1) } else { *p }).collect();
        assert_eq!(folded_edges(&flat, &folded, &triangles), n);
        // A source already creased there is not counted.
        assert_eq!(folded_edges(&folded, &folded, &triangles), 0);
    }
}
