//! Reference points (paper §4.1): for each garment vertex p_g, one or two pairs (p_b, p_m) of
//! a bone point and a skin point, with the offset o = |p_g − p_m|.
//!
//! For every bone i: p_b = closest point of bone i to p_g, p_m = the crossing of segment
//! [p_b, p_g] with the character's surface closest to p_g (the last crossing going out).
//! score_i = |p_g − p_m| · exp(+⟨v_b, v⟩² / σ²), v = unit(p_g − p_b), σ = 0.1.
//!
//! Departures from the printed text, after ALGORITHM.md:
//! - The sign of the exponent is `+` (the printed `−` would prefer non-orthogonal bones).
//! - A bone is a candidate only if it is within `candidate_distance_factor` (2×) of the
//!   nearest bone and the segment crosses the *body* exactly once (`single_crossing`); far
//!   bones whose end happens to be orthogonal otherwise win at hollows. Crossings of inner
//!   garment layers (§5.4) do not count against that rule but can be p_m.
//! - Several references (`ReferenceBlend::Scores`, the default): every candidate whose score
//!   ratio to the best, r = s/s₁, is below `tie_ratio` (2) is kept, with weight
//!   w ∝ λ(r) = 1 − smoothstep((r − 1)/(tie_ratio − 1)), normalised to sum 1. The weights are
//!   then continuous wherever the scores are. The paper keeps only the best two: where a
//!   third candidate overtakes the second the reference jumps, and at the symmetry plane,
//!   where the left and right bones tie and take both places, every change of which pair of
//!   bones ties is a jump (docs/decisions/0002-reference-blend-by-scores-tie-ratio-2.md).
//! - `ReferenceBlend::Pair` (the paper's rule, for comparison): the second best fades in
//!   below `tie_ratio` with λ(r), and the weights are w₂ = λ·b(t), w₁ = 1 − w₂, where b(t) is
//!   the paper's arctan blend on the parameter t of p_g projected on [p_b¹, p_b²],
//!   renormalised to span [0, 1]: b(t) = (atan(5(t − ½)) + atan(5/2)) / (2 atan(5/2)).
//!   b(1 − t) = 1 − b(t), so the weights are continuous where best and second swap (r = 1).
//! - Fallbacks, so every vertex gets a reference: without a single-crossing candidate any
//!   crossing is accepted; a vertex inside the body (no crossing at all) references its
//!   nearest bone and the closest skin point with a negative offset.
//!
//! Notation: `Reference { bone ≙ i, tau ≙ parameter of p_b, bone_point ≙ p_b, skin ≙ p_m,
//! offset ≙ o, weight ≙ w }`.

use glam::DVec3;

use crate::correspondence::SkinPoint;
use crate::skeleton::Bones;
use crate::spatial::{Bvh, SegmentHit};

/// Options of §4.1.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceOptions {
    /// σ of the orthogonality factor (0.1 in the paper).
    pub sigma: f64,
    /// Candidate bones must be within this factor of the nearest bone's distance.
    pub candidate_distance_factor: f64,
    /// Require exactly one crossing of the body along [p_b, p_g].
    pub single_crossing: bool,
    /// Further references fade in below this score ratio to the best (≥ 1; 1 keeps one).
    pub tie_ratio: f64,
    /// How references within the tie ratio are weighted.
    pub blend: ReferenceBlend,
    /// k of the arctan blend b(t) ∝ atan(k(t − ½)) (5 in the paper; smaller is smoother).
    pub blend_steepness: f64,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        Self { sigma: 0.1, candidate_distance_factor: 2.0, single_crossing: true, tie_ratio: 2.0, blend: ReferenceBlend::Scores, blend_steepness: 5.0 }
    }
}

/// The weights of the references of a vertex (see the module header).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceBlend {
    /// Every candidate within the tie ratio, weighted by its score ratio (the default).
    Scores,
    /// The paper's rule: the best and the second best, blended by the arctan of the
    /// position between their bone points.
    Pair,
}

/// One reference pair of a garment vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    pub bone: usize,
    pub tau: f64,
    pub bone_point: DVec3,
    pub skin: SkinPoint,
    /// Signed offset o (negative if p_g was inside the body).
    pub offset: f64,
    pub weight: f64,
    pub score: f64,
    /// ⟨unit(p_m − p_b), d_b⟩ on the source: 0 when p_b is inside its bone, the offset's
    /// slant beyond a bone end (used by the proportional scaling, §4.2).
    pub bone_cosine: f64,
}

/// The one or two references of a vertex (weights sum to 1).
#[derive(Clone, Debug, PartialEq)]
pub struct VertexReferences {
    pub refs: Vec<Reference>,
}

impl VertexReferences {
    /// The reference with the largest weight.
    pub fn primary(&self) -> &Reference {
        self.refs
            .iter()
            .max_by(|a, b| a.weight.total_cmp(&b.weight))
            .expect("every vertex has a reference")
    }
}

/// The surface references are taken on: the body, optionally followed by inner layers.
pub struct ReferenceSurface<'a> {
    pub bvh: &'a Bvh,
    /// Triangles `< body_triangles` are the body; the rest are inner garment layers.
    pub body_triangles: usize,
}

/// Normalised arctan blend b(t) ∈ [0, 1], b(½) = ½, paper steepness 5.
pub fn blend(t: f64) -> f64 {
    blend_with(t, 5.0)
}

/// b(t) = (atan(k(t − ½)) + atan(k/2)) / (2 atan(k/2)).
pub fn blend_with(t: f64, steepness: f64) -> f64 {
    let k = steepness.max(1e-6);
    let half = (0.5 * k).atan();
    ((k * (t - 0.5)).atan() + half) / (2.0 * half)
}

/// s / s_best, with a floor so that tight vertices (offsets near 0) do not make tiny
/// differences look like large ratios.
fn score_ratio(r: &Reference, best: &Reference) -> f64 {
    const SCORE_FLOOR: f64 = 1e-3;
    (r.score + SCORE_FLOOR) / (best.score + SCORE_FLOOR)
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Computes the references of every garment vertex. `positions` and all geometry are in the
/// internal unit. Returns `None` if there are no bones or no surface.
pub fn reference_points(
    positions: &[DVec3],
    surface: &ReferenceSurface<'_>,
    bones: &Bones,
    options: &ReferenceOptions,
) -> Option<Vec<VertexReferences>> {
    if bones.is_empty() || surface.bvh.is_empty() {
        return None;
    }
    let mut hits: Vec<SegmentHit> = Vec::new();
    let mut candidates: Vec<Reference> = Vec::with_capacity(8);
    let mut out = Vec::with_capacity(positions.len());
    for &pg in positions {
        let closest: Vec<(f64, DVec3, f64)> = bones
            .bones
            .iter()
            .map(|b| {
                let (tau, pb) = b.closest_point(pg);
                (tau, pb, pb.distance(pg))
            })
            .collect();
        let nearest = closest.iter().map(|c| c.2).fold(f64::INFINITY, f64::min);
        candidates.clear();
        let mut any_crossing: Vec<Reference> = Vec::new();
        for (i, &(tau, pb, dist)) in closest.iter().enumerate() {
            if dist > options.candidate_distance_factor * nearest + 1e-9 {
                continue;
            }
            surface.bvh.segment_hits_into(pb, pg, 1e-9, &mut hits);
            let Some(last) = hits.last() else { continue };
            let body_crossings = hits.iter().filter(|h| (h.triangle as usize) < surface.body_triangles).count();
            let tri = surface.bvh.triangles[last.triangle as usize];
            let pm = last.barycentric.x * surface.bvh.positions[tri[0] as usize]
                + last.barycentric.y * surface.bvh.positions[tri[1] as usize]
                + last.barycentric.z * surface.bvh.positions[tri[2] as usize];
            let v = (pg - pb).normalize_or_zero();
            let vb = bones.bones[i].direction();
            let offset = pg.distance(pm);
            let score = offset * (vb.dot(v).powi(2) / (options.sigma * options.sigma)).min(700.0).exp();
            let r = Reference {
                bone: i,
                tau,
                bone_point: pb,
                skin: SkinPoint { triangle: last.triangle, barycentric: last.barycentric, position: pm, bone: i, tau },
                offset,
                weight: 1.0,
                score,
                bone_cosine: vb.dot(v),
            };
            if !options.single_crossing || body_crossings == 1 {
                candidates.push(r);
            } else if body_crossings > 0 {
                any_crossing.push(r);
            }
        }
        if candidates.is_empty() {
            candidates = any_crossing;
        }
        if candidates.is_empty() {
            out.push(VertexReferences { refs: vec![inside_fallback(pg, surface, bones, &closest)] });
            continue;
        }
        candidates.sort_by(|a, b| a.score.total_cmp(&b.score));
        let best = candidates[0];
        let mut refs = vec![best];
        if options.blend == ReferenceBlend::Scores && candidates.len() > 1 && options.tie_ratio > 1.0 {
            // Every candidate within the tie ratio, weighted by how close its score is to
            // the best one's: continuous wherever the scores are.
            let fade = |r: &Reference| 1.0 - smoothstep((score_ratio(r, &best) - 1.0) / (options.tie_ratio - 1.0));
            refs = candidates.iter().filter(|r| fade(r) > 0.0).copied().collect();
            let total: f64 = refs.iter().map(fade).sum();
            for r in &mut refs {
                r.weight = fade(r) / total;
            }
        } else if candidates.len() > 1 && options.tie_ratio > 1.0 {
            let second = candidates[1];
            let ratio = score_ratio(&second, &best);
            let lambda = 1.0 - smoothstep((ratio - 1.0) / (options.tie_ratio - 1.0));
            if lambda > 0.0 {
                let seg = second.bone_point - best.bone_point;
                let t = if seg.length_squared() > 1e-12 {
                    ((pg - best.bone_point).dot(seg) / seg.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.5
                };
                let w2 = lambda * blend_with(t, options.blend_steepness);
                refs[0].weight = 1.0 - w2;
                refs.push(Reference { weight: w2, ..second });
            }
        }
        out.push(VertexReferences { refs });
    }
    Some(out)
}

/// A vertex inside the body: nearest bone, closest skin point, negative offset.
fn inside_fallback(pg: DVec3, surface: &ReferenceSurface<'_>, bones: &Bones, closest: &[(f64, DVec3, f64)]) -> Reference {
    let (bone, &(tau, pb, _)) = closest
        .iter()
        .enumerate()
        .min_by(|a, b| a.1 .2.total_cmp(&b.1 .2))
        .expect("bones are not empty");
    let cp = surface.bvh.closest_point(pg).expect("surface is not empty");
    let offset = -(cp.point.distance(pg));
    let bone_cosine = bones.bones[bone].direction().dot((cp.point - pb).normalize_or_zero());
    Reference {
        bone,
        tau,
        bone_point: pb,
        skin: SkinPoint { triangle: cp.triangle, barycentric: cp.barycentric, position: cp.point, bone, tau },
        offset,
        weight: 1.0,
        score: f64::INFINITY,
        bone_cosine,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Bone;
    use crate::test_support::uv_sphere;

    /// Two "legs": ellipsoids around two vertical bones at x = ±12.
    fn legs() -> (Bvh, Bones) {
        let (p, t) = uv_sphere(1.0, 32, 24);
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for side in [-1.0, 1.0] {
            let base = positions.len() as u32;
            positions.extend(p.iter().map(|q| DVec3::new(side * 12.0 + 7.0 * q.x, 40.0 * q.y, 7.0 * q.z)));
            triangles.extend(t.iter().map(|tri| tri.map(|i| i + base)));
        }
        let bone = |x: f64| Bone { parent: 0, child: 1, name: format!("leg{x}"), head: DVec3::new(x, 30.0, 0.0), tail: DVec3::new(x, -30.0, 0.0) };
        (Bvh::new(positions, triangles), Bones { bones: vec![bone(-12.0), bone(12.0)] })
    }

    #[test]
    fn a_point_beside_one_leg_has_one_reference_with_the_skin_offset() {
        let (bvh, bones) = legs();
        let surface = ReferenceSurface { bvh: &bvh, body_triangles: bvh.triangles.len() };
        let pg = DVec3::new(22.0, 0.0, 0.0);
        let r = reference_points(&[pg], &surface, &bones, &ReferenceOptions::default()).unwrap();
        assert_eq!(r[0].refs.len(), 1);
        let f = r[0].refs[0];
        assert_eq!(f.bone, 1);
        assert!((f.offset - 3.0).abs() < 0.05, "offset {}", f.offset);
        assert!((f.tau - 0.5).abs() < 1e-9);
    }

    #[test]
    fn between_the_legs_two_references_blend_continuously() {
        let (bvh, bones) = legs();
        let surface = ReferenceSurface { bvh: &bvh, body_triangles: bvh.triangles.len() };
        let points: Vec<DVec3> = (0..=40).map(|k| DVec3::new(-4.0 + 0.2 * k as f64, 0.0, 9.0)).collect();
        let refs = reference_points(&points, &surface, &bones, &ReferenceOptions::default()).unwrap();
        let weight_right = |vr: &VertexReferences| vr.refs.iter().filter(|r| r.bone == 1).map(|r| r.weight).sum::<f64>();
        let mid = &refs[20];
        assert_eq!(mid.refs.len(), 2);
        assert!((weight_right(mid) - 0.5).abs() < 0.05, "{}", weight_right(mid));
        for w in refs.windows(2) {
            let (a, b) = (weight_right(&w[0]), weight_right(&w[1]));
            assert!((a - b).abs() < 0.2, "jump {a} → {b}");
            assert!(b >= a - 1e-9, "weights of the right leg grow to the right");
        }
        assert!(weight_right(&refs[0]) < 0.2 && weight_right(&refs[40]) > 0.8);
    }

    /// The legs plus a horizontal hip bone above them in its own ellipsoid: going up the
    /// symmetry plane in front of the crotch, the tied left and right legs hand over to the
    /// hip. The paper's best-two rule jumps there (the tied pair fills both places until the
    /// hip wins, then one leg is dropped with half the weight); the score blend does not.
    #[test]
    fn weights_are_continuous_where_a_third_bone_takes_over() {
        let (legs, mut bones) = legs();
        let (p, t) = uv_sphere(1.0, 32, 24);
        let mut positions = legs.positions.clone();
        let mut triangles = legs.triangles.clone();
        let base = positions.len() as u32;
        positions.extend(p.iter().map(|q| DVec3::new(22.0 * q.x, 36.0 + 8.0 * q.y, 7.0 * q.z)));
        triangles.extend(t.iter().map(|tri| tri.map(|i| i + base)));
        let bvh = Bvh::new(positions, triangles);
        bones.bones.push(Bone { parent: 2, child: 3, name: "hip".into(), head: DVec3::new(-12.0, 36.0, 0.0), tail: DVec3::new(12.0, 36.0, 0.0) });
        let surface = ReferenceSurface { bvh: &bvh, body_triangles: bvh.triangles.len() };
        let points: Vec<DVec3> = (0..=80).map(|k| DVec3::new(0.0, 10.0 + 0.25 * k as f64, 10.0)).collect();
        let weights = |options: &ReferenceOptions| -> Vec<[f64; 3]> {
            reference_points(&points, &surface, &bones, options)
                .unwrap()
                .iter()
                .map(|vr| {
                    let mut w = [0.0; 3];
                    for r in &vr.refs {
                        w[r.bone] += r.weight;
                    }
                    w
                })
                .collect()
        };
        let largest_step = |w: &[[f64; 3]]| {
            w.windows(2).map(|p| (0..3).map(|b| (p[0][b] - p[1][b]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max)
        };
        let scores = weights(&ReferenceOptions::default());
        // The hand-over happens: legs first, the hip at the end.
        assert!(scores[0][2] < 0.05 && scores[80][2] > 0.95, "{:?} … {:?}", scores[0], scores[80]);
        assert!(largest_step(&scores) < 0.15, "score blend jumps by {}", largest_step(&scores));
        let pair = weights(&ReferenceOptions { blend: ReferenceBlend::Pair, tie_ratio: 1.25, ..Default::default() });
        assert!(largest_step(&pair) > 0.3, "the paper's rule was expected to jump ({})", largest_step(&pair));
    }

    #[test]
    fn blend_spans_zero_to_one_and_is_odd_symmetric() {
        assert!(blend(0.0).abs() < 1e-12 && (blend(1.0) - 1.0).abs() < 1e-12);
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            assert!((blend(1.0 - t) - (1.0 - blend(t))).abs() < 1e-12);
        }
    }
}
