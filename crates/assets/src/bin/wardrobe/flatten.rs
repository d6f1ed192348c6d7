//! The source sewing pattern of every panel (paper §5.5): LSCM start, ARAP refinement
//! (`regrade_core::patterns`) with every boundary edge held at its 3D length (so the two
//! sides of a seam, flattened in different panels, sew together), then a rigid rotation that puts the grain line (the panel's
//! vertical centre line, top to bottom) along −V, at true scale in metres. Reports the
//! Sander L² stretch of the pattern against the 3D panel, plain and normalised.

use glam::{DVec2, DVec3};
use regrade_core::patterns::arap::{refine_arap, ArapOptions};
use regrade_core::patterns::lscm::flatten_lscm;
use regrade_core::patterns::seams::boundary_edges;
use regrade_core::patterns::stretch::{l2_stretch, Stretch};

use crate::error::WardrobeError;
use crate::panels::SplitMesh;

/// Weight of the held boundary edges relative to one triangle's ARAP stiffness (the grading
/// uses 1500, `ArapOptions::default`): the two sides of every seam then sew together
/// within 0.3 mm (30, the earlier balance towards true-scale area, left up to 4.3 mm on the
/// A-line skirt's side seams and 9 mm on the trousers, which graded patterns relative to the
/// source would keep); the cost is area: a doubly curved panel whose boundary keeps its 3D
/// length gains or loses area inside (up to 2.3 %, the flared overskirt's front).
const HELD_EDGE_WEIGHT: f64 = 1000.0;

pub struct Flattened {
    pub uv: Vec<DVec2>,
    pub stretch: Vec<Stretch>,
}

/// The LSCM flattening of one panel, mirrored if needed so its triangles keep their 3D
/// winding (counter-clockwise in the plane).
pub fn lscm_start(positions: &[DVec3], triangles: &[[u32; 3]], panel: usize) -> Result<Vec<DVec2>, WardrobeError> {
    let mut start = flatten_lscm(positions, triangles, panel)?;
    let signed: f64 = triangles
        .iter()
        .map(|t| (start[t[1] as usize] - start[t[0] as usize]).perp_dot(start[t[2] as usize] - start[t[0] as usize]))
        .sum();
    if signed < 0.0 {
        start.iter_mut().for_each(|p| p.x = -p.x);
    }
    Ok(start)
}

pub fn flatten(mesh: &SplitMesh) -> Result<Flattened, WardrobeError> {
    let mut uv = vec![DVec2::ZERO; mesh.positions.len()];
    let mut stretch = Vec::new();
    for (index, (_, vertices, triangles)) in mesh.panels.iter().enumerate() {
        let p3: Vec<DVec3> = mesh.positions[vertices.clone()].to_vec();
        let local: Vec<[u32; 3]> =
            mesh.triangles[triangles.clone()].iter().map(|t| t.map(|v| v - vertices.start as u32)).collect();
        let start = lscm_start(&p3, &local, index)?;
        let options = ArapOptions { max_iterations: 300, relative_tolerance: 1e-10, held_edge_weight: HELD_EDGE_WEIGHT, bend_weight: 0.0, straight_bend_factor: 1.0, accelerate: false };
        let mut flat = refine_arap(&p3, &local, &start, &boundary_edges(&local), &options, index)?.uv;
        // Grain: the mean of the bottom row minus the mean of the top row (the panel's
        // vertical, hanging direction) is turned to −V; the top row's mean goes to the origin.
        let mut grain = DVec2::ZERO;
        let ys: Vec<f64> = p3.iter().map(|p| p.y).collect();
        let y_max = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let y_min = ys.iter().cloned().fold(f64::INFINITY, f64::min);
        let (mut top_sum, mut top_n, mut bottom_sum, mut bottom_n) = (DVec2::ZERO, 0.0, DVec2::ZERO, 0.0);
        for (i, &y) in ys.iter().enumerate() {
            if (y - y_max).abs() < 1e-6 {
                top_sum += flat[i];
                top_n += 1.0;
            } else if (y - y_min).abs() < 1e-6 {
                bottom_sum += flat[i];
                bottom_n += 1.0;
            }
        }
        if top_n > 0.0 && bottom_n > 0.0 {
            grain = bottom_sum / bottom_n - top_sum / top_n;
        }
        if grain.length() > 0.0 {
            let angle = (-std::f64::consts::FRAC_PI_2) - grain.y.atan2(grain.x);
            let (s, c) = angle.sin_cos();
            let origin = top_sum / top_n.max(1.0);
            flat.iter_mut().for_each(|p| {
                let q = *p - origin;
                *p = DVec2::new(c * q.x - s * q.y, s * q.x + c * q.y);
            });
        }
        stretch.push(l2_stretch(&flat, &p3, &local));
        uv[vertices.clone()].copy_from_slice(&flat);
    }
    Ok(Flattened { uv, stretch })
}
