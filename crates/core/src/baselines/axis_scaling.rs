//! Axis-aligned scaling (Cordier, Seo, Magnenat-Thalmann 2003, as the paper describes it in
//! §2): the garment is scaled vertically by the ratio of body heights (from the ground) and
//! horizontally by the ratio of hip girths, about the hip cross-section's centre.
//!
//! Hip girth: the perimeter of the body's horizontal cross-section, maximal over planes
//! between 40 % and 60 % of the height (the hips are the widest section of the lower torso).
//!
//! Notation: s_y = H_t / H_s, s_h = G_t / G_s, c = centre of the hip section.

use glam::{DVec3, Vec3};

use crate::mesh::TriMesh;

/// Perimeter and centroid of the section of `body` by the plane y = `height`.
pub fn girth_at(body: &TriMesh, height: f64) -> (f64, DVec3) {
    let mut length = 0.0;
    let mut centre = DVec3::ZERO;
    for t in 0..body.triangle_count() {
        let c = body.corners(t).map(|p| p.as_dvec3());
        let mut pts = Vec::with_capacity(2);
        for k in 0..3 {
            let (a, b) = (c[k], c[(k + 1) % 3]);
            let (da, db) = (a.y - height, b.y - height);
            if (da < 0.0) != (db < 0.0) {
                let s = da / (da - db);
                pts.push(a + s * (b - a));
            }
        }
        if pts.len() == 2 {
            let l = pts[0].distance(pts[1]);
            length += l;
            centre += l * 0.5 * (pts[0] + pts[1]);
        }
    }
    (length, if length > 0.0 { centre / length } else { DVec3::ZERO })
}

fn hip_section(body: &TriMesh) -> (f64, DVec3, f64, f64) {
    let b = body.bounds();
    let (lo, hi) = (b.min.y as f64, b.max.y as f64);
    let mut best = (0.0, DVec3::ZERO);
    for k in 0..=40 {
        let y = lo + (hi - lo) * (0.4 + 0.2 * k as f64 / 40.0);
        let g = girth_at(body, y);
        if g.0 > best.0 {
            best = g;
        }
    }
    (best.0, best.1, lo, hi)
}

/// The garment scaled from the source body to the target body.
pub fn axis_aligned_scaling(source_body: &TriMesh, target_body: &TriMesh, garment: &[Vec3]) -> Vec<Vec3> {
    let (gs, cs, ls, hs) = hip_section(source_body);
    let (gt, ct, lt, ht) = hip_section(target_body);
    let sy = if hs > ls { (ht - lt) / (hs - ls) } else { 1.0 };
    let sh = if gs > 0.0 { gt / gs } else { 1.0 };
    garment
        .iter()
        .map(|p| {
            let p = p.as_dvec3();
            DVec3::new(ct.x + sh * (p.x - cs.x), lt + sy * (p.y - ls), ct.z + sh * (p.z - cs.z)).as_vec3()
        })
        .collect()
}
