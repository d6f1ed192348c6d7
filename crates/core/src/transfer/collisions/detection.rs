//! Collision detection (paper §5.3, Eq. 5 in ray form): for vertex p̃ with primary target
//! bone point p̂_b, the ray from p̂_b through p̃ is cast against the target surface (body, then
//! finished inner layers). Along the ray the body winding starts at 1 (bones are inside) and
//! changes by ∓1 at each exit/entry crossing; p̃ collides with the body when the winding is
//! still positive at distance D − ε (D = |p̃ − p̂_b|), i.e. p̃ is inside or less than ε
//! outside. It collides with an inner layer when that layer crosses the ray at h > D − ε
//! before the ray re-enters the body. The skin distance h_s is the first body exit beyond D
//! (or the farthest inner-layer crossing), and the resolved target is
//! p̂ = p̂_b + (h_s + 2ε)·unit(p̃ − p̂_b): 2ε so that a vertex that lands near its new p̂ is not
//! detected again.
//!
//! Beyond the paper: a vertex inside another part of the body than its bone's (the ray left
//! the bone's own lobe and entered another one before p̃, as between the arm and the torso of
//! a heavy target) goes 2ε out of its closest skin point instead; going on along the ray
//! would cross the whole other part. A winding-number backstop on the body alone, and one
//! behind the inner layers, catch what the ray misses
//! (docs/decisions/0015-collision-detection-and-resolution-beyond-the-paper.md).
//!
//! Notation: `bone_points[v]` ≙ p̂_b of v's primary reference; `height` ≙ ⟨p̃, up⟩.

use glam::DVec3;

use crate::spatial::{Bvh, SegmentHit};

/// What [`body_pokes`] tests: the garment's triangles and the body's edges; and, per garment
/// vertex, whether its collision is settled (settled collisions do not hold the pokes back).
#[derive(Clone, Copy)]
pub struct Pokes<'a> {
    pub triangles: &'a [[u32; 3]],
    pub body_edges: &'a [[u32; 2]],
    pub settled: &'a [bool],
}

/// A colliding vertex and where its p̂ goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collision {
    pub vertex: usize,
    pub height: f64,
    pub resolved: DVec3,
}

/// The surface collisions are tested against.
pub struct CollisionSurface<'a> {
    pub bvh: &'a Bvh,
    pub body_triangles: usize,
    /// The body alone, for the winding-number backstop (see [`detect`]); `body_sign` = +1
    /// when its triangles wind outward, −1 otherwise.
    pub body: Option<&'a Bvh>,
    pub body_sign: f64,
    /// The finished inner layers alone with their outward winding, for the layer backstop.
    pub layers: Option<(&'a Bvh, &'a [bool])>,
}

/// Tests one vertex; returns the resolved target if it collides.
pub fn test_vertex(
    x: DVec3,
    bone_point: DVec3,
    surface: &CollisionSurface<'_>,
    margin: f64,
    hits: &mut Vec<SegmentHit>,
) -> Option<DVec3> {
    let (d, dir, reach) = bone_ray(x, bone_point, surface.bvh, margin, hits)?;
    let at = |h: &SegmentHit| h.s * reach;
    let is_body = |h: &SegmentHit| (h.triangle as usize) < surface.body_triangles;
    let mut body = hits.iter().filter(|h| is_body(h));
    // Winding before the first body crossing: 1 if the ray starts inside (first crossing exits).
    let w0 = match body.next() {
        Some(first) if first.exiting => 1,
        Some(_) => 0,
        None => return in_front_of_layer(hits, d, dir, reach, bone_point, margin, surface.body_triangles),
    };
    let mut w = w0;
    let mut w_at_point = w0;
    let mut exited_before = false;
    let mut exit_beyond: Option<f64> = None;
    for h in hits.iter().filter(|h| is_body(h)) {
        let hh = at(h);
        w += if h.exiting { -1 } else { 1 };
        if hh < d - margin {
            w_at_point = w;
            exited_before |= h.exiting;
        }
        if hh > d - margin && w <= 0 && exit_beyond.is_none() {
            exit_beyond = Some(hh);
        }
    }
    let layer_h = layer_height(hits, d, reach, surface.body_triangles);
    let body_collides = w_at_point > 0;
    let layer_collides = layer_h > d - margin;
    if !body_collides && !layer_collides {
        return None;
    }
    // Inside another part of the body than the bone's own (the ray left the bone's lobe and
    // entered this one before p̃): going on along the ray crosses that part, so the vertex
    // goes to its closest skin point instead (see the module header).
    if body_collides && exited_before && !layer_collides {
        if let Some(body) = surface.body {
            return inside_backstop_at(x, body, surface.body_sign, margin);
        }
    }
    let mut skin = f64::NEG_INFINITY;
    if body_collides {
        skin = skin.max(exit_beyond.unwrap_or(d));
    }
    if layer_collides {
        skin = skin.max(layer_h);
    }
    Some(bone_point + dir * (skin + 2.0 * margin))
}

/// The bone ray of a vertex: from p̂_b through p̃ and far enough beyond to find the exit of a
/// deep penetration; its hits in `hits`, and D = |p̃ − p̂_b|, its direction and its length.
fn bone_ray(x: DVec3, bone_point: DVec3, bvh: &Bvh, margin: f64, hits: &mut Vec<SegmentHit>) -> Option<(f64, DVec3, f64)> {
    let offset = x - bone_point;
    let d = offset.length();
    let dir = offset.try_normalize()?;
    let reach = ray_reach(d, margin);
    bvh.segment_hits_into(bone_point, bone_point + dir * reach, 1e-10, hits);
    Some((d, dir, reach))
}

/// How far a ray looks beyond a point D from its start.
fn ray_reach(d: f64, margin: f64) -> f64 {
    2.0 * d + 20.0 * margin + 10.0
}

/// The farthest inner-layer crossing of a bone ray before the ray re-enters the body beyond
/// p̃ (its lobe), as a distance along the ray; −∞ when there is none.
fn layer_height(hits: &[SegmentHit], d: f64, reach: f64, body_triangles: usize) -> f64 {
    let is_body = |h: &SegmentHit| (h.triangle as usize) < body_triangles;
    let lobe_end = hits.iter().filter(|h| is_body(h) && !h.exiting && h.s * reach > d).map(|h| h.s * reach).next().unwrap_or(f64::INFINITY);
    hits.iter().filter(|h| !is_body(h)).map(|h| h.s * reach).filter(|&hh| hh < lobe_end).fold(f64::NEG_INFINITY, f64::max)
}

/// The resolved target 2ε in front of the inner layer the bone ray crosses beyond p̃ − ε.
fn in_front_of_layer(hits: &[SegmentHit], d: f64, dir: DVec3, reach: f64, bone_point: DVec3, margin: f64, body_triangles: usize) -> Option<DVec3> {
    let layer_h = layer_height(hits, d, reach, body_triangles);
    (layer_h > d - margin).then(|| bone_point + dir * (layer_h + 2.0 * margin))
}

/// All colliding vertices, highest first.
///
/// Backstop beyond the paper: the bone ray only sees the skin in its own direction ("in
/// theory the garment can intersect other areas on the skin", §5.3), so a vertex between the
/// legs can enter the other thigh unseen. When the rays find nothing, vertices whose body
/// winding number exceeds ½ are collisions too, resolved to their closest body point pushed
/// 2ε out along that triangle's outward normal.
pub fn detect(x: &[DVec3], bone_points: &[DVec3], edges: &[[u32; 2]], surface: &CollisionSurface<'_>, margin: f64, up: DVec3) -> Vec<Collision> {
    let mut hits = Vec::new();
    let mut out: Vec<Collision> = x
        .iter()
        .zip(bone_points)
        .enumerate()
        .filter_map(|(v, (&p, &b))| {
            test_vertex(p, b, surface, margin, &mut hits).map(|resolved| Collision { vertex: v, height: p.dot(up), resolved })
        })
        .collect();
    // The winding pass is the expensive one: run it only once the rays see nothing.
    if out.is_empty() {
        if let Some(body) = surface.body {
            out = x
                .iter()
                .enumerate()
                .filter_map(|(v, &p)| {
                    inside_backstop(p, body, surface.body_sign, margin).map(|resolved| Collision { vertex: v, height: p.dot(up), resolved })
                })
                .collect();
        }
    }
    // Then the inner layers: a vertex behind an inner layer (its closest inner point, inside a
    // face and within 5 cm, sees it on the body side) goes 2ε in front of that point.
    if out.is_empty() {
        if let Some((layers, outward)) = surface.layers {
            out = x
                .iter()
                .enumerate()
                .filter_map(|(v, &p)| {
                    behind_layer(p, layers, outward, margin).map(|resolved| Collision { vertex: v, height: p.dot(up), resolved })
                })
                .collect();
        }
    }
    // Last, the edges: the body poking through between two vertices that are both outside.
    if out.is_empty() {
        if let Some(body) = surface.body {
            out = crossing_edges(x, edges, body, surface.body_sign, margin, up, false);
        }
    }
    out.sort_by(|a, b| b.height.total_cmp(&a.height).then(a.vertex.cmp(&b.vertex)));
    out
}

/// Detection by winding number (the contact method's, beyond the paper): right on open,
/// multi-shell, overlapping and non-manifold bodies, where counting crossings along the bone ray
/// goes wrong (an overlapping shell adds crossings that never leave the body).
///
/// A vertex collides with the body when its generalized winding number is ½ or more (inside
/// any shell), or when it is outside but nearer than ε to the skin. An inside vertex goes to the
/// first point 2ε beyond a body crossing of its bone ray (from p̃ on, outward) whose winding
/// number is below ½, or to its closest skin point pushed 2ε out along that triangle's outward
/// normal when that is outside and less than half as far (a vertex inside another body part
/// than its bone's; when that point is inside another shell, the crease's way out or the
/// nearest way out with room, docs/decisions/0035-the-nearest-way-out-with-room.md); a near
/// vertex goes 2ε from its closest skin point, away from it. Inner
/// layers as in [`detect`] (bone ray, then the closest-point backstop). Then every edge with
/// both ends clear that still crosses the body ([`crossing_edges`]). Highest first.
///
/// With `clearance`, a vertex that was clear at the last full test and has stayed inside the
/// surface-free ball found then ([`Clearance`]) is not tested again, nor an edge that stays in
/// such a ball; the caller runs a test without skips before it trusts an empty result.
///
/// With `pokes`, when nothing else collides (or only settled vertices do), garment triangles
/// the body pokes through between their vertices are collisions of their vertices
/// ([`body_pokes`]; a vertex already colliding keeps its own collision).
#[allow(clippy::too_many_arguments)]
pub fn detect_by_winding(
    x: &[DVec3],
    bone_points: &[DVec3],
    edges: &[[u32; 2]],
    surface: &CollisionSurface<'_>,
    margin: f64,
    up: DVec3,
    mut clearance: Option<&mut Clearance>,
    pokes: Option<Pokes<'_>>,
) -> Vec<Collision> {
    let Some(body) = surface.body else {
        return detect(x, bone_points, edges, surface, margin, up);
    };
    let sign = surface.body_sign;
    let mut hits = Vec::new();
    let mut out: Vec<Collision> = Vec::new();
    let mut colliding = vec![false; x.len()];
    if let Some(c) = clearance.as_deref_mut() {
        c.skipped = 0;
    }
    for (v, (&p, &b)) in x.iter().zip(bone_points).enumerate() {
        if let Some(c) = clearance.as_deref_mut() {
            if c.holds(v, p, margin) {
                c.skipped += 1;
                continue;
            }
        }
        let resolved = body_collision(p, b, body, sign, margin, &mut hits).or_else(|| {
            let (layers, outward) = surface.layers?;
            layer_collision(p, b, surface, margin, &mut hits)
                .or_else(|| behind_layer(p, layers, outward, margin))
        });
        if let Some(c) = clearance.as_deref_mut() {
            c.record(v, p, resolved.is_none().then(|| surface.bvh.closest_point(p)).flatten().map(|cp| cp.distance_squared.sqrt()));
        }
        if let Some(resolved) = resolved {
            colliding[v] = true;
            out.push(Collision {
                vertex: v,
                height: p.dot(up),
                resolved,
            });
        }
    }
    // An edge inside one end's surface-free ball cannot cross the surface: the balls of the
    // vertices skipped, and those just recorded for the vertices tested clear.
    let in_ball = |v: u32, other: u32| {
        let (v, other) = (v as usize, other as usize);
        clearance.as_deref().is_some_and(|c| c.contains_segment(v, x[v], x[other]))
    };
    let clear: Vec<[u32; 2]> = edges
        .iter()
        .copied()
        .filter(|&[a, b]| !colliding[a as usize] && !colliding[b as usize] && !in_ball(a, b) && !in_ball(b, a))
        .collect();
    out.extend(crossing_edges(x, &clear, body, sign, margin, up, true));
    // Pokes only once the vertex and edge tests find nothing unsettled: those resolve first,
    // and the pokes left are where the body bulges through triangles whose vertices are all
    // outside.
    if let Some(p) = pokes.filter(|p| out.iter().all(|c| p.settled[c.vertex])) {
        for c in &out {
            colliding[c.vertex] = true;
        }
        let pokes = body_pokes(x, p.triangles, body, p.body_edges, sign, margin, up);
        out.extend(pokes.into_iter().filter(|c| !colliding[c.vertex]));
    }
    out.sort_by(|a, b| b.height.total_cmp(&a.height).then(a.vertex.cmp(&b.vertex)));
    out
}

/// Per vertex, a ball free of the collision surface (body and inner layers) around where the
/// vertex was last found clear: while the vertex stays more than ε inside its ball it cannot
/// have reached the surface, so it is still clear (exact on closed surfaces; the winding number
/// of an open body may pass ½ off its surface, which the final test without skips catches).
#[derive(Clone, Debug, Default)]
pub struct Clearance {
    anchor: Vec<DVec3>,
    /// The ball's radius; 0: test the vertex.
    radius: Vec<f64>,
    /// Vertices the last detection skipped.
    pub skipped: usize,
}

impl Clearance {
    pub fn new(vertices: usize) -> Clearance {
        Clearance { anchor: vec![DVec3::ZERO; vertices], radius: vec![0.0; vertices], skipped: 0 }
    }

    /// Tests every vertex again at the next detection.
    pub fn forget_all(&mut self) {
        self.radius.iter_mut().for_each(|r| *r = 0.0);
    }

    /// Tests vertex `v` again at the next detection.
    pub fn forget(&mut self, v: usize) {
        self.radius[v] = 0.0;
    }

    fn holds(&self, v: usize, p: DVec3, margin: f64) -> bool {
        self.radius[v] > 0.0 && p.distance(self.anchor[v]) < self.radius[v] - margin
    }

    /// The segment from `p` (vertex `v`) to `q` lies in `v`'s ball.
    fn contains_segment(&self, v: usize, p: DVec3, q: DVec3) -> bool {
        p.distance(self.anchor[v]) + p.distance(q) < self.radius[v]
    }

    fn record(&mut self, v: usize, p: DVec3, clear_distance: Option<f64>) {
        self.anchor[v] = p;
        self.radius[v] = clear_distance.unwrap_or(0.0);
    }
}

fn outside(body: &Bvh, sign: f64, q: DVec3) -> bool {
    body.winding_number(q, 2.0) * sign < 0.5
}

/// The body part of [`detect_by_winding`] for one vertex.
fn body_collision(p: DVec3, bone: DVec3, body: &Bvh, sign: f64, margin: f64, hits: &mut Vec<SegmentHit>) -> Option<DVec3> {
    if outside(body, sign, p) {
        let cp = body.closest_point_within(p, margin)?;
        let away = (p - cp.point).try_normalize().unwrap_or_else(|| outward_normal(body, cp.triangle, sign));
        return Some(cp.point + away * (2.0 * margin));
    }
    let mut along_ray = None;
    if let Some(dir) = (p - bone).try_normalize() {
        let reach = ray_reach(p.distance(bone), margin);
        body.segment_hits_into(p, p + dir * reach, 1e-10, hits);
        along_ray = hits.iter().map(|h| p + dir * (h.s * reach + 2.0 * margin)).find(|&q| outside(body, sign, q));
    }
    // The closest skin point pushed 2ε out along its normal; pushed off one part of the body
    // into another (overlapping shells, a crease), the way out of both, else the nearest way
    // out to a place with room (see `nearest_exit`), within a fifth of the ray's.
    let closest = body.closest_point(p).and_then(|cp| {
        let q = cp.point + outward_normal(body, cp.triangle, sign) * (2.0 * margin);
        if outside(body, sign, q) {
            return Some(q);
        }
        clear_point(q, body, sign, 2.0 * margin)
    });
    let closest = match (closest, along_ray) {
        (None, Some(r)) => nearest_exit(p, body, sign, margin, 0.2 * r.distance(p), hits),
        (c, _) => c,
    };
    match (along_ray, closest) {
        (Some(r), Some(c)) if 2.0 * c.distance(p) < r.distance(p) => Some(c),
        (Some(r), _) => Some(r),
        (None, c) => c,
    }
}

/// A point near `q` outside the body and at least `clearance` from it: alternating pushes off
/// the closest skin point (along the way from it when `q` is outside, along its outward normal
/// when inside), so that a point pushed off one side of a crease into the other side is pushed
/// back out of that one, and ends up on the crease's bisector. `None` after 12 pushes.
fn clear_point(q: DVec3, body: &Bvh, sign: f64, clearance: f64) -> Option<DVec3> {
    let mut q = q;
    for _ in 0..12 {
        let is_outside = outside(body, sign, q);
        let cp = body.closest_point(q)?;
        let d = cp.distance_squared.sqrt();
        if is_outside && d >= 0.999 * clearance {
            return Some(q);
        }
        let away = if is_outside { (q - cp.point).try_normalize().unwrap_or_else(|| outward_normal(body, cp.triangle, sign)) } else { outward_normal(body, cp.triangle, sign) };
        q = cp.point + away * clearance;
    }
    None
}

/// The nearest way out of the body from an inside point `p` along the 26 lattice directions,
/// within `limit`, to a place with room for the fabric: along each direction, the first point
/// 2ε beyond a body crossing whose winding number is below ½, moved by [`clear_point`] at most
/// 2ε to be 2ε clear of every part of the body. A way out into a pinch (the gap behind an armpit,
/// narrower than 4ε) has no such point and is not taken.
fn nearest_exit(p: DVec3, body: &Bvh, sign: f64, margin: f64, limit: f64, hits: &mut Vec<SegmentHit>) -> Option<DVec3> {
    let mut best: Option<(f64, DVec3)> = None;
    for i in -1i32..=1 {
        for j in -1i32..=1 {
            for k in -1i32..=1 {
                let Some(d) = DVec3::new(i as f64, j as f64, k as f64).try_normalize() else { continue };
                let reach = best.map_or(limit, |(b, _)| b.min(limit));
                body.segment_hits_into(p, p + d * reach, 1e-10, hits);
                if let Some((_, q)) = hits.iter().map(|h| (h.s * reach, p + d * (h.s * reach + 2.0 * margin))).find(|&(_, q)| outside(body, sign, q)) {
                    if let Some(q) = clear_point(q, body, sign, 2.0 * margin).filter(|c| c.distance(q) <= 2.0 * margin) {
                        let h = q.distance(p);
                        if best.is_none_or(|(b, _)| h < b) {
                            best = Some((h, q));
                        }
                    }
                }
            }
        }
    }
    best.map(|(_, q)| q)
}

/// The unit normal of a body triangle, outward (`sign` = the body's winding sign).
fn outward_normal(body: &Bvh, triangle: u32, sign: f64) -> DVec3 {
    let [a, b, c] = body.corners(triangle as usize);
    (b - a).cross(c - a).normalize_or_zero() * sign
}

/// An inner-layer crossing of the bone ray beyond p̃ − ε, before the ray re-enters the body.
fn layer_collision(p: DVec3, bone: DVec3, surface: &CollisionSurface<'_>, margin: f64, hits: &mut Vec<SegmentHit>) -> Option<DVec3> {
    let (d, dir, reach) = bone_ray(p, bone, surface.bvh, margin, hits)?;
    in_front_of_layer(hits, d, dir, reach, bone, margin, surface.body_triangles)
}

/// Edges crossing the body (beyond the paper): for each, the body's closest surface point c to
/// the middle m of the part of the edge inside, with its outward normal n; both ends of the
/// edge go out along n by the depth ⟨c − m, n⟩ plus 2ε, so the edge clears the surface there.
/// A vertex on several such edges takes the largest push.
///
/// With `mean_normal` (the winding detection's), n is the mean outward normal of the
/// triangles the edge crosses when it crosses more than one: an edge across a crease, where
/// two parts of the body meet (an armpit), goes out of the crease instead of along one side's
/// normal into the other side (docs/decisions/0030-the-contact-front-and-settled-collisions.md).
fn crossing_edges(x: &[DVec3], edges: &[[u32; 2]], body: &Bvh, sign: f64, margin: f64, up: DVec3, mean_normal: bool) -> Vec<Collision> {
    let mut push: Vec<Option<DVec3>> = vec![None; x.len()];
    let mut hits = Vec::new();
    for &[a, b] in edges {
        let (pa, pb) = (x[a as usize], x[b as usize]);
        body.segment_hits_into(pa, pb, 1e-9, &mut hits);
        let (Some(first), Some(last)) = (hits.first(), hits.last()) else { continue };
        let m = pa + (pb - pa) * (0.5 * (first.s + last.s));
        let Some(cp) = body.closest_point(m) else { continue };
        let mut n = outward_normal(body, cp.triangle, sign);
        if mean_normal && hits.len() > 1 {
            if let Some(mean) = hits.iter().map(|h| outward_normal(body, h.triangle, sign)).sum::<DVec3>().try_normalize() {
                n = mean;
            }
        }
        let shift = n * ((cp.point - m).dot(n).max(0.0) + 2.0 * margin);
        for v in [a, b] {
            keep_largest(&mut push[v as usize], shift);
        }
    }
    pushed(x, &push, up)
}

/// Keeps the longer of a vertex's pushes.
fn keep_largest(slot: &mut Option<DVec3>, shift: DVec3) {
    if slot.is_none_or(|s| s.length_squared() < shift.length_squared()) {
        *slot = Some(shift);
    }
}

/// The pushed vertices as collisions, resolved to their position plus their push.
fn pushed(x: &[DVec3], push: &[Option<DVec3>], up: DVec3) -> Vec<Collision> {
    push.iter()
        .enumerate()
        .filter_map(|(v, shift)| shift.map(|shift| Collision { vertex: v, height: x[v].dot(up), resolved: x[v] + shift }))
        .collect()
}

/// Garment triangles the body pokes through between their vertices: a body edge (both ends
/// on the skin) that crosses a garment triangle, as a curved body bulges through a flat one.
/// The triangle's three vertices go out along its normal (turned to the body's outside at the
/// crossing) until both ends of the edge are 2ε behind it. The largest push per vertex.
fn body_pokes(x: &[DVec3], triangles: &[[u32; 3]], body: &Bvh, body_edges: &[[u32; 2]], sign: f64, margin: f64, up: DVec3) -> Vec<Collision> {
    if triangles.is_empty() {
        return Vec::new();
    }
    let cloth = Bvh::new(x.to_vec(), triangles.to_vec());
    let mut push: Vec<Option<DVec3>> = vec![None; x.len()];
    let mut hits = Vec::new();
    for &[a, b] in body_edges {
        let (pa, pb) = (body.positions[a as usize], body.positions[b as usize]);
        cloth.segment_hits_into(pa, pb, 1e-9, &mut hits);
        for hit in &hits {
            let t = triangles[hit.triangle as usize];
            let [p0, p1, p2] = t.map(|v| x[v as usize]);
            let mut m = (p1 - p0).cross(p2 - p0).normalize_or_zero();
            let at = pa + (pb - pa) * hit.s;
            let Some(cp) = body.closest_point(at) else { continue };
            if m.dot(outward_normal(body, cp.triangle, sign)) < 0.0 {
                m = -m;
            }
            let rise = (pa - p0).dot(m).max((pb - p0).dot(m)).max(0.0) + 2.0 * margin;
            for v in t {
                keep_largest(&mut push[v as usize], m * rise);
            }
        }
    }
    pushed(x, &push, up)
}

fn behind_layer(p: DVec3, layers: &Bvh, outward: &[bool], margin: f64) -> Option<DVec3> {
    let cp = layers.closest_point_within(p, 5.0)?;
    if cp.barycentric.min_element() <= 1e-6 {
        return None;
    }
    let [a, b, c] = layers.corners(cp.triangle as usize);
    let mut n = (b - a).cross(c - a).normalize_or_zero();
    if !outward.get(cp.triangle as usize).copied().unwrap_or(true) {
        n = -n;
    }
    ((p - cp.point).dot(n) < 0.5 * margin).then(|| cp.point + n * (2.0 * margin))
}

fn inside_backstop(p: DVec3, body: &Bvh, sign: f64, margin: f64) -> Option<DVec3> {
    if body.winding_number(p, 2.0) * sign <= 0.5 {
        return None;
    }
    inside_backstop_at(p, body, sign, margin)
}

/// The closest body point to `p`, pushed 2ε out along its triangle's outward normal.
fn inside_backstop_at(p: DVec3, body: &Bvh, sign: f64, margin: f64) -> Option<DVec3> {
    let cp = body.closest_point(p)?;
    Some(cp.point + outward_normal(body, cp.triangle, sign) * (2.0 * margin))
}

/// The highest triangle adjacent to `vertex` (by centroid height), preferring one not yet in F.
pub fn highest_adjacent_triangle(
    vertex: usize,
    vertex_triangles: &[Vec<u32>],
    triangles: &[[u32; 3]],
    x: &[DVec3],
    tight: &[bool],
    up: DVec3,
) -> Option<usize> {
    let height = |t: u32| -> f64 { triangles[t as usize].iter().map(|&i| x[i as usize].dot(up)).sum::<f64>() / 3.0 };
    let adjacent = vertex_triangles.get(vertex)?;
    let pick = |free_only: bool| {
        adjacent
            .iter()
            .copied()
            .filter(|&t| !free_only || !tight[t as usize])
            .max_by(|&a, &b| height(a).total_cmp(&height(b)))
    };
    pick(true).or_else(|| pick(false)).map(|t| t as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::uv_sphere;

    /// An edge through a sphere with both ends outside (a knee between two garment vertices):
    /// nothing collides by the vertex tests, the edge pass moves both ends out, and the edge
    /// between the resolved ends no longer crosses.
    #[test]
    fn an_edge_through_the_body_with_both_ends_outside_is_pushed_clear() {
        let (p, t) = uv_sphere(5.0, 48, 32);
        let n = t.len();
        let bvh = Bvh::new(p, t);
        let bone = DVec3::ZERO;
        let x = [DVec3::new(-4.0, 4.0, 0.0), DVec3::new(4.0, 4.0, 0.0)];
        assert!(!bvh.contains(x[0]) && !bvh.contains(x[1]) && !bvh.segment_hits(x[0], x[1], 1e-9).is_empty());
        let surface = CollisionSurface { bvh: &bvh, body_triangles: n, body: Some(&bvh), body_sign: 1.0, layers: None };
        let bones = [DVec3::new(-4.0, 0.0, 0.0), DVec3::new(4.0, 0.0, 0.0)];
        assert!(detect(&x, &bones, &[], &surface, 0.1, DVec3::Y).is_empty(), "no vertex collides");
        let found = detect(&x, &bones, &[[0, 1]], &surface, 0.1, DVec3::Y);
        assert_eq!(found.len(), 2);
        let resolved: Vec<DVec3> = [0, 1].map(|v| found.iter().find(|c| c.vertex == v).expect("both ends").resolved).to_vec();
        assert!(bvh.segment_hits(resolved[0], resolved[1], 1e-9).is_empty(), "{resolved:?} still crosses");
        assert!(resolved.iter().all(|r| r.y > 4.0), "pushed outward (up here): {resolved:?}");
        let _ = bone;
    }

    /// Two overlapping spheres (an arm run into the torso): an edge across the crease where they
    /// meet, both ends outside, crosses one sphere's skin and the other's buried inside it.
    /// Pushed round after round as the last resort does, the edge goes out of the crease along
    /// the mean normal of what it crosses, clear in fewer rounds and with its ends staying in
    /// the crease; along the closest point's normal (the buried sphere's) it slides sideways
    /// over the other sphere.
    #[test]
    fn an_edge_across_a_crease_goes_out_of_it() {
        let (p, t) = uv_sphere(1.0, 96, 64);
        let mut positions: Vec<DVec3> = p.iter().map(|q| *q + DVec3::X * 0.8).collect();
        positions.extend(p.iter().map(|q| *q - DVec3::X * 0.8));
        let offset = p.len() as u32;
        let mut triangles = t.clone();
        triangles.extend(t.iter().map(|f| f.map(|i| i + offset)));
        let body = Bvh::new(positions, triangles);
        let start = [DVec3::new(0.02, 0.55, -0.5), DVec3::new(0.02, 0.55, 0.5)];
        assert!(start.iter().all(|&q| outside(&body, 1.0, q)));
        let rounds = |mean_normal: bool| {
            let mut x = start.to_vec();
            for round in 1..=40 {
                let found = crossing_edges(&x, &[[0, 1]], &body, 1.0, 0.01, DVec3::Y, mean_normal);
                if found.is_empty() {
                    return (round, x);
                }
                for c in found {
                    x[c.vertex] = c.resolved;
                }
            }
            (usize::MAX, x)
        };
        let (mean_rounds, mean_x) = rounds(true);
        let (closest_rounds, closest_x) = rounds(false);
        assert!(mean_x.iter().all(|&q| outside(&body, 1.0, q)), "{mean_x:?}");
        assert!(mean_rounds < closest_rounds, "mean normal {mean_rounds} rounds, closest point's {closest_rounds}");
        let sideways = |x: &[DVec3]| x.iter().map(|q| q.x.abs()).fold(0.0, f64::max);
        assert!(sideways(&mean_x) < 0.05 && sideways(&mean_x) < sideways(&closest_x), "{mean_x:?} against {closest_x:?}");
    }

    /// The body pokes through a garment triangle (a sphere's cap through a flat triangle whose
    /// vertices are all outside) while another vertex is inside: the pokes wait while that
    /// collision is unsettled and are found beside it once it is settled.
    #[test]
    fn pokes_wait_for_unsettled_collisions_only() {
        let (p, t) = uv_sphere(5.0, 48, 32);
        let n = t.len();
        let body_edges = crate::mesh::unique_edges(&t);
        let bvh = Bvh::new(p, t);
        let surface = CollisionSurface { bvh: &bvh, body_triangles: n, body: Some(&bvh), body_sign: 1.0, layers: None };
        let x = [DVec3::new(-6.0, 4.9, -6.0), DVec3::new(6.0, 4.9, -6.0), DVec3::new(0.0, 4.9, 8.0), DVec3::new(0.0, 0.0, 4.0)];
        let triangles = [[0, 1, 2]];
        let bones = [DVec3::ZERO; 4];
        let found = |settled: &[bool]| {
            let pokes = Pokes { triangles: &triangles, body_edges: &body_edges, settled };
            let mut v: Vec<usize> = detect_by_winding(&x, &bones, &[], &surface, 0.01, DVec3::Y, None, Some(pokes)).iter().map(|c| c.vertex).collect();
            v.sort();
            v
        };
        assert_eq!(found(&[false; 4]), vec![3]);
        assert_eq!(found(&[false, false, false, true]), vec![0, 1, 2, 3]);
    }

    /// Detection with a clearance cache finds exactly what a full detection finds, step after
    /// step, while points wander in and out of a sphere and along edges through it, and skips
    /// the points that stayed well clear.
    #[test]
    fn detection_with_clearance_finds_what_full_detection_finds() {
        let (p, t) = uv_sphere(5.0, 32, 24);
        let n = t.len();
        let bvh = Bvh::new(p, t);
        let surface = CollisionSurface { bvh: &bvh, body_triangles: n, body: Some(&bvh), body_sign: 1.0, layers: None };
        let mut state = 12345u64;
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut x: Vec<DVec3> = (0..200).map(|_| DVec3::new(next(), next(), next()) * 16.0).collect();
        let edges: Vec<[u32; 2]> = (0..199).map(|i| [i, i + 1]).collect();
        let bones = vec![DVec3::ZERO; x.len()];
        let mut clearance = Clearance::new(x.len());
        let mut skipped = 0;
        for step in 0..30 {
            let full = detect_by_winding(&x, &bones, &edges, &surface, 0.1, DVec3::Y, None, None);
            let cached = detect_by_winding(&x, &bones, &edges, &surface, 0.1, DVec3::Y, Some(&mut clearance), None);
            assert_eq!(cached, full, "step {step}");
            skipped += clearance.skipped;
            // Small moves for most points, a few large ones.
            for (i, q) in x.iter_mut().enumerate() {
                let scale = if i % 17 == step % 17 { 6.0 } else { 0.4 };
                *q += DVec3::new(next(), next(), next()) * scale;
            }
        }
        assert!(skipped > 1000, "{skipped} vertex tests skipped");
    }

    /// A vertex just inside the *other* thigh is invisible to its own bone ray; the
    /// winding-number backstop of `detect` catches it.
    #[test]
    fn vertex_just_inside_another_body_part_is_caught_by_the_backstop() {
        let (p, t) = uv_sphere(5.0, 32, 24);
        let mut positions: Vec<DVec3> = p.iter().map(|q| *q + DVec3::new(-6.0, 0.0, 0.0)).collect();
        let mut triangles = t.clone();
        let base = positions.len() as u32;
        positions.extend(p.iter().map(|q| *q + DVec3::new(6.0, 0.0, 0.0)));
        triangles.extend(t.iter().map(|tri| tri.map(|i| i + base)));
        let n = triangles.len();
        let bvh = Bvh::new(positions, triangles);
        let bone = DVec3::new(-6.0, 0.0, 0.0);
        let x = [DVec3::new(1.1, 0.01, 0.0), DVec3::new(0.0, 0.01, 0.0)];
        let rays_only = CollisionSurface { bvh: &bvh, body_triangles: n, body: None, body_sign: 1.0, layers: None };
        assert!(detect(&x, &[bone, bone], &[], &rays_only, 0.3, DVec3::Y).is_empty(), "the ray test alone misses it");
        let with_backstop = CollisionSurface { bvh: &bvh, body_triangles: n, body: Some(&bvh), body_sign: 1.0, layers: None };
        let found = detect(&x, &[bone, bone], &[], &with_backstop, 0.3, DVec3::Y);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].vertex, 0);
        assert!(!bvh.contains(found[0].resolved), "resolved outside: {}", found[0].resolved);
    }

    /// A vertex deep inside another body part than its bone's lobe (an armhole inside a heavy
    /// torso) goes to the near skin of that part, not along the ray through it.
    #[test]
    fn vertex_inside_another_body_part_goes_to_its_near_skin() {
        let (p, t) = uv_sphere(5.0, 32, 24);
        let mut positions: Vec<DVec3> = p.iter().map(|q| *q + DVec3::new(-6.0, 0.0, 0.0)).collect();
        let mut triangles = t.clone();
        let base = positions.len() as u32;
        // The "torso": a large sphere beside the "arm".
        positions.extend(p.iter().map(|q| 4.0 * *q + DVec3::new(21.0, 0.0, 0.0)));
        triangles.extend(t.iter().map(|tri| tri.map(|i| i + base)));
        let n = triangles.len();
        let bvh = Bvh::new(positions, triangles);
        let bone = DVec3::new(-6.0, 0.0, 0.0);
        let x = DVec3::new(3.0, 0.5, 0.0); // 2 cm inside the torso's near side (x = 1)
        let surface = CollisionSurface { bvh: &bvh, body_triangles: n, body: Some(&bvh), body_sign: 1.0, layers: None };
        let mut hits = Vec::new();
        let resolved = test_vertex(x, bone, &surface, 0.3, &mut hits).expect("collides");
        assert!(!bvh.contains(resolved), "resolved outside: {resolved}");
        assert!(resolved.distance(x) < 3.0, "near skin, not the far side (x = 41): {resolved}");
    }

    /// A closed box, wound outward.
    fn box_mesh(lo: DVec3, hi: DVec3, positions: &mut Vec<DVec3>, triangles: &mut Vec<[u32; 3]>) {
        let base = positions.len() as u32;
        positions.extend((0..8).map(|c| DVec3::new(if c & 1 == 0 { lo.x } else { hi.x }, if c & 2 == 0 { lo.y } else { hi.y }, if c & 4 == 0 { lo.z } else { hi.z })));
        let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        for [a, b, c, d] in faces {
            triangles.push([a, b, c].map(|k| base + k));
            triangles.push([a, c, d].map(|k| base + k));
        }
    }

    /// A body of two overlapping shells (an arm run into the torso, as game characters are
    /// often built): a vertex inside the arm, 1 mm in front of the torso's side, which is buried
    /// in the arm there. Its closest skin point is that buried side, and 2ε out along its normal
    /// is still inside the arm; the bone ray (from the torso's middle) leaves the arm 2 cm away.
    /// The vertex goes to the nearest way out with room for the fabric instead, 3 mm away
    /// through the arm's underside: outside, 2ε clear of both shells.
    #[test]
    fn a_vertex_inside_an_overlapping_shell_takes_the_nearest_way_out_with_room() {
        let (mut positions, mut triangles) = (Vec::new(), Vec::new());
        box_mesh(DVec3::splat(-5.0), DVec3::splat(5.0), &mut positions, &mut triangles);
        box_mesh(DVec3::new(3.0, -1.0, -1.0), DVec3::new(12.0, 1.0, 1.0), &mut positions, &mut triangles);
        let body = Bvh::new(positions, triangles);
        assert!((body.winding_number_exact(DVec3::ZERO) - 1.0).abs() < 1e-9 && (body.winding_number_exact(DVec3::new(4.0, 0.0, 0.0)) - 2.0).abs() < 1e-9, "two shells wound outward");
        let margin = 0.05;
        let x = DVec3::new(5.1, -0.7, 0.0);
        let closest = body.closest_point(x).expect("a closest point");
        assert!((closest.point.x - 5.0).abs() < 1e-9, "the closest skin point is the torso's buried side: {:?}", closest.point);
        assert!(!outside(&body, 1.0, x) && !outside(&body, 1.0, closest.point + DVec3::X * (2.0 * margin)), "inside the arm, and 2ε off the torso's side too");
        let mut hits = Vec::new();
        let resolved = body_collision(x, DVec3::ZERO, &body, 1.0, margin, &mut hits).expect("collides");
        let ray_exit = (1..4000).map(|k| x + x.normalize() * (k as f64 * 0.001)).find(|&q| outside(&body, 1.0, q)).expect("the ray leaves the body");
        assert!(outside(&body, 1.0, resolved), "resolved outside: {resolved}");
        let room = body.closest_point(resolved).expect("a closest point").distance_squared.sqrt();
        assert!(room >= 1.99 * margin, "{resolved} only {room} from the skin");
        assert!(resolved.distance(x) < 0.5 && 4.0 * resolved.distance(x) < ray_exit.distance(x), "{resolved} ({}) against the ray's exit {ray_exit} ({})", resolved.distance(x), ray_exit.distance(x));
    }

    /// An outer-layer vertex behind an inner layer that its bone ray does not see; the
    /// inner-layer backstop puts it in front.
    #[test]
    fn vertex_behind_an_inner_layer_is_put_in_front_of_it() {
        let (p, t) = uv_sphere(20.0, 32, 24);
        let n = t.len();
        // Body followed by an inner layer: a square at z = 25 facing +z (away from the body).
        let mut positions = p.clone();
        let mut triangles = t.clone();
        let base = positions.len() as u32;
        let square = [DVec3::new(-3.0, -3.0, 25.0), DVec3::new(3.0, -3.0, 25.0), DVec3::new(3.0, 3.0, 25.0), DVec3::new(-3.0, 3.0, 25.0)];
        positions.extend_from_slice(&square);
        triangles.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        let combined = Bvh::new(positions, triangles);
        let body = Bvh::new(p, t);
        let layer = Bvh::new(square.to_vec(), vec![[0, 1, 2], [0, 2, 3]]);
        let outward = [true, true];
        // 1 mm behind the layer near its edge, seen from a bone point off to the side: the
        // ray leaves past the square's edge.
        let bone = DVec3::new(-15.0, 0.0, 10.0);
        let x = [DVec3::new(2.9, 0.0, 24.9), DVec3::new(0.5, 0.2, 25.5)];
        let rays_only = CollisionSurface { bvh: &combined, body_triangles: n, body: Some(&body), body_sign: 1.0, layers: None };
        assert!(detect(&x, &[bone, bone], &[], &rays_only, 0.15, DVec3::Y).is_empty(), "the rays miss it");
        let surface = CollisionSurface { bvh: &combined, body_triangles: n, body: Some(&body), body_sign: 1.0, layers: Some((&layer, &outward)) };
        let found = detect(&x, &[bone, bone], &[], &surface, 0.15, DVec3::Y);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].vertex, 0);
        assert!(found[0].resolved.z > 25.0, "{}", found[0].resolved);
    }

    #[test]
    fn vertex_inside_a_sphere_collides_and_is_pushed_out() {
        let (positions, triangles) = uv_sphere(10.0, 32, 24);
        let n = triangles.len();
        let bvh = Bvh::new(positions, triangles);
        let surface = CollisionSurface { bvh: &bvh, body_triangles: n, body: None, body_sign: 1.0, layers: None };
        let mut hits = Vec::new();
        let inside = DVec3::new(9.0, 0.5, 0.3);
        let r = test_vertex(inside, DVec3::ZERO, &surface, 0.3, &mut hits).expect("collides");
        assert!(r.length() > 10.0 && r.length() < 10.0 + 0.7, "{}", r.length());
        assert!(test_vertex(DVec3::new(12.0, 0.5, 0.3), DVec3::ZERO, &surface, 0.3, &mut hits).is_none());
        // Within the margin outside the skin: still a collision.
        assert!(test_vertex(DVec3::new(10.1, 0.0, 0.0), DVec3::ZERO, &surface, 0.3, &mut hits).is_some());
    }
}
