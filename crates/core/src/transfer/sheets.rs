//! Garments of two sheets (beyond the paper): a shell thickened in a modelling tool has its
//! inner sheet a few millimetres behind its outer one, wound the other way, and a collar or a
//! hem folded over has its two plies so. The sheets are one surface to the method, each vertex
//! placed by its own references, so the collision handling, pushing the inner sheet out of the
//! body, can push it through the outer one (the lining shows through the shell).
//!
//! On the source, a vertex whose ray inward (along −n, n its vertex normal) meets, within
//! `max_thickness`, a triangle of the garment that faces the other way (n_t · n < −½) and is
//! nearer the body is on an outer sheet: it is paired with that point of the inner sheet
//! (triangle and barycentrics) and the distance, the sheet thickness d. After the collisions,
//! each paired vertex whose gap ⟨x − q, n⟩ to its point q on the inner sheet has fallen below
//! d/2 collides: it goes outward, away from the body, to q + d n (n its normal on the
//! result), as a contact of the collision handling (contact method) and, for what is left when
//! the handling stops, moved there directly.

use glam::DVec3;

use crate::mesh::vertex_normals;
use crate::spatial::Bvh;

/// An outer-sheet vertex, the inner-sheet point behind it on the source and their distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SheetPair {
    pub vertex: u32,
    pub triangle: u32,
    pub barycentric: DVec3,
    pub thickness: f64,
}

/// The outer-sheet vertices of a garment `source` (see the module header) against `body`.
pub fn sheet_pairs(source: &[DVec3], triangles: &[[u32; 3]], body: &Bvh, max_thickness: f64) -> Vec<SheetPair> {
    if triangles.is_empty() || max_thickness.is_nan() || max_thickness <= 0.0 {
        return Vec::new();
    }
    let cloth = Bvh::new(source.to_vec(), triangles.to_vec());
    let normals = vertex_normals(source, triangles, DVec3::Y);
    let face = |t: u32| {
        let [a, b, c] = cloth.corners(t as usize);
        (b - a).cross(c - a).normalize_or_zero()
    };
    let body_distance = |p: DVec3| body.closest_point(p).map_or(f64::INFINITY, |c| c.distance_squared.sqrt());
    let mut hits = Vec::new();
    let mut pairs = Vec::new();
    for (v, (&p, &n)) in source.iter().zip(&normals).enumerate() {
        if n == DVec3::ZERO {
            continue;
        }
        let start = p - n * (1e-3 * max_thickness);
        cloth.segment_hits_into(start, p - n * max_thickness, 1e-12, &mut hits);
        let behind = hits.iter().find(|h| !triangles[h.triangle as usize].contains(&(v as u32)) && face(h.triangle).dot(n) < -0.5);
        let Some(hit) = behind else { continue };
        let q = start + (p - n * max_thickness - start) * hit.s;
        if body_distance(q) < body_distance(p) {
            pairs.push(SheetPair { vertex: v as u32, triangle: hit.triangle, barycentric: hit.barycentric, thickness: p.distance(q) });
        }
    }
    pairs
}

/// The paired vertices of `x` that have come within half their thickness of their inner-sheet
/// point (or behind it), each with where it goes: that point plus the thickness along its
/// normal. The collision handling takes them as collisions (contacts), so the fabric around
/// follows smoothly.
pub fn sheets_too_close(x: &[DVec3], triangles: &[[u32; 3]], pairs: &[SheetPair]) -> Vec<(usize, DVec3)> {
    if pairs.is_empty() {
        return Vec::new();
    }
    let normals = vertex_normals(x, triangles, DVec3::Y);
    pairs
        .iter()
        .filter_map(|pair| {
            let [a, b, c] = triangles[pair.triangle as usize].map(|i| x[i as usize]);
            let q = a * pair.barycentric.x + b * pair.barycentric.y + c * pair.barycentric.z;
            let (v, n) = (pair.vertex as usize, normals[pair.vertex as usize]);
            ((x[v] - q).dot(n) < 0.5 * pair.thickness).then(|| (v, q + n * pair.thickness))
        })
        .collect()
}

/// Moves each paired vertex of `x` that has come within half its thickness of its inner-sheet
/// point (or behind it) out to the full thickness, the last resort after the collision
/// handling; returns the vertices moved.
pub fn keep_sheets_apart(x: &mut [DVec3], triangles: &[[u32; 3]], pairs: &[SheetPair]) -> usize {
    if pairs.is_empty() {
        return 0;
    }
    let moves = sheets_too_close(x, triangles, pairs);
    for &(v, to) in &moves {
        x[v] = to;
    }
    moves.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::uv_sphere;

    /// Two spheres, the inner one 3 mm smaller and wound inward (a thickened shell), around a
    /// small body: every outer vertex is paired at 3 mm, no inner one; squeezed so the inner
    /// sheet passes through the outer one, the outer sheet is moved back out to 3 mm in front.
    #[test]
    fn the_outer_sheet_stays_in_front_of_the_inner_one() {
        let (outer, triangles) = uv_sphere(0.2, 24, 16);
        let n = outer.len() as u32;
        let mut source = outer.clone();
        source.extend(outer.iter().map(|p| *p * (0.197 / 0.2)));
        let mut all = triangles.clone();
        all.extend(triangles.iter().map(|t| [t[0] + n, t[2] + n, t[1] + n]));
        let (body_p, body_t) = uv_sphere(0.1, 16, 12);
        let body = Bvh::new(body_p, body_t);
        let pairs = sheet_pairs(&source, &all, &body, 0.015);
        assert!(pairs.len() as u32 >= n - 2, "{} of {n} outer vertices paired", pairs.len());
        assert!(pairs.iter().all(|p| p.vertex < n && p.triangle as usize >= triangles.len()));
        assert!(pairs.iter().all(|p| (p.thickness - 0.003).abs() < 2e-4), "thickness");
        // The inner sheet pushed out 2 mm beyond the outer one on one side.
        let mut x = source.clone();
        for p in x.iter_mut().skip(n as usize).filter(|p| p.x > 0.05) {
            *p *= 0.205 / 0.197;
        }
        let moved = keep_sheets_apart(&mut x, &all, &pairs);
        assert!(moved > 0);
        for pair in &pairs {
            let [a, b, c] = all[pair.triangle as usize].map(|i| x[i as usize]);
            let q = a * pair.barycentric.x + b * pair.barycentric.y + c * pair.barycentric.z;
            let v = pair.vertex as usize;
            assert!(x[v].length() > q.length() + 0.0015, "vertex {v}: {} against {}", x[v].length(), q.length());
        }
        // Untouched where the sheets kept their distance.
        assert!(x.iter().take(n as usize).zip(&source).filter(|(_, s)| s.x < -0.05).all(|(a, b)| a == b));
    }
}
