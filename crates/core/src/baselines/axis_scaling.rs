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

/// Where triangle `t` of `body` crosses the plane y = `height`: the two crossed edges (each by
/// its vertices, the smaller first) and the crossing points; `None` unless exactly two edges
/// cross.
fn plane_segment(body: &TriMesh, t: usize, height: f64) -> Option<[((u32, u32), DVec3); 2]> {
    let (c, tri) = (body.corners(t).map(|p| p.as_dvec3()), body.triangles[t]);
    let mut ends = [((0, 0), DVec3::ZERO); 2];
    let mut count = 0;
    for k in 0..3 {
        let (a, b) = (c[k], c[(k + 1) % 3]);
        let (da, db) = (a.y - height, b.y - height);
        if (da < 0.0) != (db < 0.0) {
            if count == 2 {
                return None;
            }
            let s = da / (da - db);
            ends[count] = ((tri[k].min(tri[(k + 1) % 3]), tri[k].max(tri[(k + 1) % 3])), a + s * (b - a));
            count += 1;
        }
    }
    (count == 2).then_some(ends)
}

/// Perimeter and centroid of the section of `body` by the plane y = `height`.
pub fn girth_at(body: &TriMesh, height: f64) -> (f64, DVec3) {
    let mut length = 0.0;
    let mut centre = DVec3::ZERO;
    for t in 0..body.triangle_count() {
        if let Some([(_, p), (_, q)]) = plane_segment(body, t, height) {
            let l = p.distance(q);
            length += l;
            centre += l * 0.5 * (p + q);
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

/// The perimeter of the longest closed piece of the section of `body` by y = `height`: the
/// section's segments joined where they share a mesh edge, so hands or arms beside the hips
/// are pieces of their own.
pub fn longest_section_loop(body: &TriMesh, height: f64) -> f64 {
    use std::collections::HashMap;
    let mut edge_ids: HashMap<(u32, u32), usize> = HashMap::new();
    let mut parent: Vec<usize> = Vec::new();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut id_of = |key: (u32, u32)| {
        *edge_ids.entry(key).or_insert_with(|| {
            parent.push(parent.len());
            parent.len() - 1
        })
    };
    let mut joined = Vec::new();
    for t in 0..body.triangle_count() {
        if let Some([(ka, p), (kb, q)]) = plane_segment(body, t, height) {
            joined.push((id_of(ka), id_of(kb), p.distance(q)));
        }
    }
    let mut segments = Vec::with_capacity(joined.len());
    for (i, j, l) in joined {
        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
        parent[ri] = rj;
        segments.push((i, l));
    }
    let mut lengths: HashMap<usize, f64> = HashMap::new();
    for (i, l) in segments {
        *lengths.entry(find(&mut parent, i)).or_default() += l;
    }
    lengths.into_values().fold(0.0, f64::max)
}

/// The hip girth of a body, metres, for ordering size series: the longest closed piece of
/// its horizontal sections ([`longest_section_loop`]) from 2 % of its height above the crotch
/// up to 60 % of its height. The crotch is the lowest level between 35 % and 60 % where the
/// longest piece grows 1.5 times over the level below (the legs join); the section just
/// above it runs along the inner thighs' fold and would overstate the hips. A body whose
/// legs never join there is measured over the whole band.
pub fn hip_girth(body: &TriMesh) -> f64 {
    let b = body.bounds();
    let (lo, hi) = (b.min.y as f64, b.max.y as f64);
    let levels: Vec<f64> = (35..=60).map(|k| longest_section_loop(body, lo + (hi - lo) * k as f64 / 100.0)).collect();
    let crotch = (1..levels.len()).find(|&k| levels[k] > 1.5 * levels[k - 1]);
    levels[crotch.map_or(0, |k| (k + 2).min(levels.len() - 1))..].iter().fold(0.0, |a: f64, &b| a.max(b))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::uv_sphere;

    fn sphere(radius: f64, at: DVec3) -> TriMesh {
        let (p, t) = uv_sphere(radius, 64, 32);
        TriMesh { positions: p.iter().map(|q| (*q + at).as_vec3()).collect(), triangles: t }
    }

    #[test]
    fn the_hip_girth_is_the_longest_piece_not_the_sum_of_the_section() {
        // A "torso" sphere of radius 0.2 and a "hand" of radius 0.05 beside it at its middle,
        // merged into one mesh of two shells.
        let (torso, hand) = (sphere(0.2, DVec3::new(0.0, 1.0, 0.0)), sphere(0.05, DVec3::new(0.4, 1.0, 0.0)));
        let mut both = torso.clone();
        let n = both.positions.len() as u32;
        both.positions.extend(&hand.positions);
        both.triangles.extend(hand.triangles.iter().map(|t| t.map(|v| v + n)));
        let whole_section = girth_at(&both, 1.0).0;
        let longest = longest_section_loop(&both, 1.0);
        assert!((longest - 2.0 * std::f64::consts::PI * 0.2).abs() < 0.005, "{longest}");
        assert!((whole_section - longest - 2.0 * std::f64::consts::PI * 0.05).abs() < 0.005, "{whole_section}");
        assert!(hip_girth(&both) <= longest + 1e-9 && hip_girth(&both) > 0.9 * longest);
    }
}
