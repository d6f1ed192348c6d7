//! Fit term (paper §5.2, Eq. 3) and the selection of the tight triangles F.
//!
//! E_fit = β Σ_{p ∈ V(F)} Σ_r w_r ⟨p̃ − p̂, d_q⟩², β = 1000 (cm units). The printed sum runs
//! over triangles and then their vertices, which counts a vertex once per tight triangle;
//! here each vertex of F counts once (a per-vertex weight, not a different energy). Tight
//! triangles leave E_shape.
//!
//! Tight set (selective relaxation, Fig. 8): triangles whose three vertices are within the
//! distance threshold of the source body *and* whose outward source normal points upward
//! (⟨n_t, up⟩ > `min_up`, 0 by default: "downward or sideways" is relaxed). Beyond the
//! paper, pieces of that set smaller than 2 cm² are dropped from it
//! ([`drop_small_tight_islands`]): specks where a loose garment touches the body.
//! (docs/decisions/0005-tight-set-threshold-auto-and-tight-min-up-0.md)
//!
//! The threshold is the paper's main stated limitation (it depends on how close the garment
//! was modelled to the body). [`TightThreshold::Auto`] derives it from the garment's own
//! garment–body distance distribution: τ = min(`factor` · d_q + `slack`, `max`), with d_q the
//! `quantile` (5 %) of the per-vertex distances — the garment's own "skin-tight" offset,
//! robust to a few vertices modelled inside the body. Defaults 2 · d₅% + 0.5 cm, at most
//! 1.5 cm: a garment modelled 3 mm off the body gets τ = 1.1 cm; one whose nearest parts are
//! 5 mm off or more (a puffer jacket) gets 1.5 cm, so its padding is not held to a new body's
//! shape as if it were skin-tight. [`TightThreshold::Fixed`] overrides it.
//!
//! Notation: `distances[v]` ≙ |p_v − closest body point|; `outward_normals[t]` ≙ n_t oriented
//! away from the body.

use glam::{DMat3, DVec3};

use super::relative_location::Frame;
use super::shape::outer;
use super::TransferOptions;
use crate::spatial::Bvh;

/// How the tight distance threshold is chosen (centimetres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TightThreshold {
    /// τ = min(`factor` · the `quantile` of the distances + `slack_cm`, `max_cm`).
    Auto { quantile: f64, factor: f64, slack_cm: f64, max_cm: f64 },
    /// A fixed threshold.
    Fixed { cm: f64 },
}

impl Default for TightThreshold {
    fn default() -> Self {
        TightThreshold::Auto { quantile: 0.05, factor: 2.0, slack_cm: 0.5, max_cm: 1.5 }
    }
}

impl TightThreshold {
    /// The threshold for this garment's distances (cm).
    pub fn resolve(&self, distances: &[f64]) -> f64 {
        match *self {
            TightThreshold::Fixed { cm } => cm,
            TightThreshold::Auto { quantile: q, factor, slack_cm, max_cm } => {
                if distances.is_empty() {
                    return 0.0;
                }
                (factor * quantile(distances, q) + slack_cm).min(max_cm)
            }
        }
    }
}

/// The tight set F of a layer, chosen on the source (§5.2), and what it was chosen from.
pub(super) struct TightSet {
    /// Each welded vertex's distance to the source surface (body and inner layers), cm.
    pub distances: Vec<f64>,
    /// Whether each triangle's winding normal points away from the body.
    pub outward_winding: Vec<bool>,
    pub tight: Vec<bool>,
    /// The distance threshold, cm.
    pub threshold: f64,
}

/// F of a layer: triangles near the source surface `surface` (whose triangles face
/// `surface_outward`) with an upward outward normal, without the pieces under
/// `tight_min_island_cm2`. `normals` are the triangles' winding normals.
pub(super) fn tight_set(
    source: &[DVec3],
    triangles: &[[u32; 3]],
    normals: &[DVec3],
    surface: &Bvh,
    surface_outward: &[DVec3],
    up: DVec3,
    options: &TransferOptions,
) -> TightSet {
    let distances: Vec<f64> =
        source.iter().map(|&p| surface.closest_point(p).map(|c| c.distance_squared.sqrt()).unwrap_or(f64::INFINITY)).collect();
    let mut outward_winding = Vec::with_capacity(triangles.len());
    let mut outward_normals = Vec::with_capacity(triangles.len());
    for (tri, &n) in triangles.iter().zip(normals) {
        let c = (source[tri[0] as usize] + source[tri[1] as usize] + source[tri[2] as usize]) / 3.0;
        let body_n = surface.closest_point(c).map(|cp| surface_outward[cp.triangle as usize]).unwrap_or(DVec3::ZERO);
        let outward = n.dot(body_n) >= 0.0;
        outward_winding.push(outward);
        outward_normals.push(if outward { n } else { -n });
    }
    let threshold = options.tight_threshold.resolve(&distances);
    let mut tight = tight_triangles(triangles, &distances, &outward_normals, up, threshold, options.tight_min_up);
    drop_small_tight_islands(triangles, source, &mut tight, options.tight_min_island_cm2);
    TightSet { distances, outward_winding, tight, threshold }
}

/// The `q`-quantile of `values` (nearest rank), 0 for none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut d = values.to_vec();
    let k = ((q.clamp(0.0, 1.0) * (d.len() - 1) as f64).round() as usize).min(d.len() - 1);
    let (_, v, _) = d.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    *v
}

/// Tight triangles: all three vertices within `threshold` and outward normal up.
pub fn tight_triangles(
    triangles: &[[u32; 3]],
    distances: &[f64],
    outward_normals: &[DVec3],
    up: DVec3,
    threshold: f64,
    min_up: f64,
) -> Vec<bool> {
    triangles
        .iter()
        .zip(outward_normals)
        .map(|(t, n)| t.iter().all(|&v| distances[v as usize] <= threshold) && n.dot(up) > min_up)
        .collect()
}

/// Smooths the §4.2 targets p̂ of the tight vertices (beyond the paper): their displacement
/// p̂ − s from the source is averaged over the 1-ring (all neighbours, tight or not),
/// k = (radius / mean edge length)² times, a diffusion over about `radius` cm; feature
/// vertices (hems, seams) and loose vertices keep theirs. Returns the vertices moved.
///
/// Why: tight regions follow p̂ (E_fit and strong E_rl hold them there, and they leave the
/// shape term), and p̂ is a per-vertex map, noisy where the references switch between bones;
/// a smooth displacement keeps the fit's offsets on average and loses the noise
/// (docs/decisions/0007-tight-target-smoothing-1-cm.md).
pub fn smooth_tight_targets(
    p_hat: &mut [DVec3],
    source: &[DVec3],
    tight_vertex: &[bool],
    fixed: &[bool],
    edges: &[([u32; 2], u32)],
    radius: f64,
) -> Vec<usize> {
    let n = p_hat.len();
    if !(radius > 0.0) || edges.is_empty() || source.len() != n {
        return Vec::new();
    }
    let Some(mean_edge) = mean_edge_length(source, edges.iter().map(|(e, _)| e)) else {
        return Vec::new();
    };
    let iterations = ((radius / mean_edge).powi(2).round() as usize).clamp(1, 400);
    let moving: Vec<bool> = (0..n).map(|v| tight_vertex[v] && !fixed[v]).collect();
    let mut d: Vec<DVec3> = p_hat.iter().zip(source).map(|(p, s)| *p - *s).collect();
    for _ in 0..iterations {
        let mut sum = d.clone();
        let mut count = vec![1.0f64; n];
        add_neighbours(edges, &d, &mut sum, &mut count);
        for v in 0..n {
            if moving[v] {
                d[v] = sum[v] / count[v];
            }
        }
    }
    let moved: Vec<usize> = (0..n).filter(|&v| moving[v]).collect();
    for &v in &moved {
        p_hat[v] = source[v] + d[v];
    }
    moved
}

/// Smooths the §4.2 targets p̂ of the loose vertices (beyond the paper): their displacement
/// p̂ − s from the source diffuses over the garment over a radius that grows with the vertex's
/// distance to the source body, `factor` × distance, at most `max_radius` cm; tight vertices
/// keep theirs and hold the diffusion. The boundary loops (hems, cuffs, necklines) are smoothed
/// along themselves first; then, in the diffusion over the garment, each keeps that
/// displacement along its bone direction `along[v]` (unit, or zero) and is free across it:
/// averaging a hem with the fabric on one side only would slide it along the body, while
/// across the bone (around the leg) it smooths as the rest. Returns the vertices moved.
///
/// Why: proportional scaling offsets each vertex from its own skin point, so loose fabric
/// copies every bulge of the target skin under it (thighs, a belly) and every switch between
/// reference bones, and the strong relative location of hems and seams locks that in. Fabric
/// at a distance d from the skin is shaped by skin features of about size d, as an offset
/// surface is: a displacement smooth at that scale keeps the place on the body and loses the
/// copied bulges (docs/decisions/0022-contacts-winding-detection-and-loose-target-smoothing.md).
pub fn smooth_loose_targets(
    p_hat: &mut [DVec3],
    source: &[DVec3],
    tight_vertex: &[bool],
    distances: &[f64],
    loops: &[Vec<u32>],
    along: &[DVec3],
    edges: &[([u32; 2], u32)],
    factor: f64,
    max_radius: f64,
) -> Vec<usize> {
    let n = p_hat.len();
    if !(factor > 0.0 && max_radius > 0.0) || edges.is_empty() || source.len() != n || distances.len() != n {
        return Vec::new();
    }
    let Some(mean_edge) = mean_edge_length(source, edges.iter().map(|(e, _)| e)) else {
        return Vec::new();
    };
    let iterations = ((max_radius / mean_edge).powi(2).round() as usize).clamp(1, 400);
    // Diffusion over k steps of rate λ spreads over about edge·√(kλ): λ = (r / R)².
    let rate: Vec<f64> = (0..n).map(|v| if tight_vertex[v] { 0.0 } else { ((factor * distances[v]).min(max_radius) / max_radius).powi(2) }).collect();
    let moved: Vec<usize> = (0..n).filter(|&v| rate[v] > 0.0).collect();
    let mut d: Vec<DVec3> = p_hat.iter().zip(source).map(|(p, s)| *p - *s).collect();
    let mut held: Vec<Option<DVec3>> = vec![None; n];
    for lp in loops.iter().filter(|lp| lp.len() >= 3) {
        let mut ring: Vec<DVec3> = lp.iter().map(|&v| d[v as usize]).collect();
        for _ in 0..iterations {
            let before = ring.clone();
            for (i, &v) in lp.iter().enumerate() {
                let r = rate[v as usize];
                let (prev, next) = (before[(i + lp.len() - 1) % lp.len()], before[(i + 1) % lp.len()]);
                ring[i] = before[i] * (1.0 - r) + (prev + next) * (0.5 * r);
            }
        }
        for (i, &v) in lp.iter().enumerate() {
            held[v as usize] = Some(ring[i]);
        }
    }
    let mut sum = vec![DVec3::ZERO; n];
    let mut count = vec![0.0f64; n];
    for _ in 0..iterations {
        sum.iter_mut().for_each(|s| *s = DVec3::ZERO);
        count.iter_mut().for_each(|c| *c = 0.0);
        add_neighbours(edges, &d, &mut sum, &mut count);
        for v in 0..n {
            if rate[v] > 0.0 && count[v] > 0.0 {
                d[v] = d[v] * (1.0 - rate[v]) + sum[v] * (rate[v] / count[v]);
                if let (Some(h), Some(&b)) = (held[v], along.get(v)) {
                    let correction = b * (h - d[v]).dot(b);
                    d[v] += correction;
                }
            }
        }
    }
    for &v in &moved {
        p_hat[v] = source[v] + d[v];
    }
    moved
}

/// Fair feature curves (beyond the paper, #24): the §4.2 targets of the seam and boundary
/// curves smoothed along the curves themselves. Proportional scaling offsets each curve vertex
/// from its own skin point, so a seam copies every bump of the target skin along it, and its
/// strong relative location locks that in: graded, a straight side seam comes out as an
/// S-curve. Here each curve vertex's displacement p̂ − s diffuses along its curve over about
/// `radius` (cm): a fair source curve plus a smooth displacement is a fair curve, at the same
/// place on the body at the scale of `radius`. Curve ends and junctions (not exactly two curve
/// neighbours: corners, where seams meet hems) keep theirs. A tight vertex keeps its own
/// displacement along `outward[v]` (its bone-to-vertex direction, unit or zero): it slides
/// along the body and keeps its fit. The change of the curves' targets then fades into the
/// fabric beside them over about `radius` (along `edges`, the garment's), so no crease runs
/// along a seam; tight fabric off the curves takes half of it, along the body only (it keeps
/// its fit). Returns the vertices moved.
pub fn smooth_feature_curves(
    p_hat: &mut [DVec3],
    source: &[DVec3],
    curve_edges: &[[u32; 2]],
    edges: &[([u32; 2], u32)],
    tight_vertex: &[bool],
    outward: &[DVec3],
    radius: f64,
) -> Vec<usize> {
    let n = p_hat.len();
    if !(radius > 0.0) || curve_edges.is_empty() || source.len() != n {
        return Vec::new();
    }
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &[a, b] in curve_edges {
        if !neighbours[a as usize].contains(&b) {
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
    }
    let moving: Vec<usize> = (0..n).filter(|&v| neighbours[v].len() == 2).collect();
    let Some(mean_edge) = mean_edge_length(source, curve_edges.iter()) else { return Vec::new() };
    if moving.is_empty() {
        return Vec::new();
    }
    // k steps of rate ½ spread over about edge·√(k/2).
    let iterations = ((2.0 * (radius / mean_edge).powi(2)).round() as usize).clamp(1, 2000);
    let original: Vec<DVec3> = p_hat.iter().zip(source).map(|(p, s)| *p - *s).collect();
    let mut d = original.clone();
    for _ in 0..iterations {
        let before = d.clone();
        for &v in &moving {
            let [a, b] = [neighbours[v][0] as usize, neighbours[v][1] as usize];
            d[v] = 0.5 * before[v] + 0.25 * (before[a] + before[b]);
        }
    }
    let tight = |v: usize| tight_vertex.get(v).copied().unwrap_or(false);
    // The part of a change of a tight vertex's target along the body (across `outward`).
    let along_body = |v: usize, change: DVec3| outward.get(v).map_or(change, |&q| change - q * change.dot(q));
    // The change δ on the curves (a tight vertex's along the body only), held there, diffused
    // into the rest with a decay that halves it about every `radius`.
    let on_curve: Vec<bool> = (0..n).map(|v| !neighbours[v].is_empty()).collect();
    let mut delta: Vec<DVec3> = (0..n)
        .map(|v| match (on_curve[v], outward.get(v).filter(|_| neighbours[v].len() == 2 && tight(v))) {
            (true, Some(&q)) => d[v] + q * (original[v] - d[v]).dot(q) - original[v],
            (true, None) => d[v] - original[v],
            (false, _) => DVec3::ZERO,
        })
        .collect();
    let Some(fabric_edge) = mean_edge_length(source, edges.iter().map(|(e, _)| e)) else { return moving };
    let steps = ((radius / fabric_edge).powi(2).round() as usize).clamp(1, 400);
    let decay = 0.5f64.powf(1.0 / steps as f64);
    let (mut sum, mut count) = (vec![DVec3::ZERO; n], vec![0.0f64; n]);
    for _ in 0..steps {
        sum.iter_mut().for_each(|x| *x = DVec3::ZERO);
        count.iter_mut().for_each(|c| *c = 0.0);
        add_neighbours(edges, &delta, &mut sum, &mut count);
        for v in 0..n {
            if !on_curve[v] && count[v] > 0.0 {
                delta[v] = sum[v] * (decay / count[v]);
                // Tight fabric slides along the body only, and takes half, keeping its fit.
                if tight(v) {
                    delta[v] = 0.5 * along_body(v, delta[v]);
                }
            }
        }
    }
    let mut moved = Vec::new();
    for v in 0..n {
        if delta[v] != DVec3::ZERO {
            p_hat[v] += delta[v];
            moved.push(v);
        }
    }
    moved
}

/// The mean edge length of `source` over `edges`, when positive.
fn mean_edge_length<'a>(source: &[DVec3], edges: impl Iterator<Item = &'a [u32; 2]>) -> Option<f64> {
    let (sum, count) = edges.fold((0.0, 0usize), |(sum, count), e| (sum + source[e[0] as usize].distance(source[e[1] as usize]), count + 1));
    let mean = sum / count as f64;
    (mean > 0.0).then_some(mean)
}

/// Adds each vertex's neighbours' `d` to `sum` and their number to `count`.
fn add_neighbours(edges: &[([u32; 2], u32)], d: &[DVec3], sum: &mut [DVec3], count: &mut [f64]) {
    for (e, _) in edges {
        let (a, b) = (e[0] as usize, e[1] as usize);
        sum[a] += d[b];
        sum[b] += d[a];
        count[a] += 1.0;
        count[b] += 1.0;
    }
}

/// The connected pieces of the tight set: triangles flagged in `tight` joined through shared
/// edges, each as (its triangles, its area in the units of `positions`²).
pub fn tight_islands(triangles: &[[u32; 3]], positions: &[DVec3], tight: &[bool]) -> Vec<(Vec<usize>, f64)> {
    let by_edge = crate::mesh::triangles_by_edge(triangles);
    let (_, areas) = crate::mesh::triangle_normals_and_areas(positions, triangles);
    let mut seen = vec![false; triangles.len()];
    let mut islands = Vec::new();
    for start in 0..triangles.len() {
        if !tight[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        let mut stack = vec![start];
        let mut members = Vec::new();
        while let Some(t) = stack.pop() {
            members.push(t);
            let tri = triangles[t];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                for &u in &by_edge[&[a.min(b), a.max(b)]] {
                    if tight[u] && !seen[u] {
                        seen[u] = true;
                        stack.push(u);
                    }
                }
            }
        }
        let area = members.iter().map(|&t| areas[t]).sum();
        islands.push((members, area));
    }
    islands
}

/// Drops the pieces of the tight set ([`tight_islands`]) smaller than `min_area` (cm², on the
/// source) from it (beyond the paper); returns how many triangles left F.
///
/// Why: the threshold test marks single triangles and specks of a few wherever a loose
/// garment happens to touch the source body; each speck pins a point of the fabric to its
/// proportional-scaling target, and where the target body bulges next to it the fabric
/// cannot follow without a cone (docs/decisions/0006-tight-pieces-under-2-cm2-are-loose.md).
pub fn drop_small_tight_islands(triangles: &[[u32; 3]], positions: &[DVec3], tight: &mut [bool], min_area: f64) -> usize {
    if !(min_area > 0.0) {
        return 0;
    }
    let mut dropped = 0;
    for (members, area) in tight_islands(triangles, positions, tight) {
        if area < min_area {
            members.iter().for_each(|&t| tight[t] = false);
            dropped += members.len();
        }
    }
    dropped
}

/// The vertices of the triangles flagged in `tight`.
pub fn tight_vertices(vertex_count: usize, triangles: &[[u32; 3]], tight: &[bool]) -> Vec<bool> {
    let mut v = vec![false; vertex_count];
    for (tri, _) in triangles.iter().zip(tight).filter(|(_, &t)| t) {
        tri.iter().for_each(|&i| v[i as usize] = true);
    }
    v
}

/// β Σ_r w_r d_q d_qᵀ.
pub fn fit_form(frames: &[Frame], beta: f64) -> DMat3 {
    frames.iter().fold(DMat3::ZERO, |acc, f| acc + outer(f.d_q, f.d_q) * (beta * f.weight))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_threshold_follows_the_garment_offset() {
        let mut d: Vec<f64> = (0..100).map(|i| if i < 30 { 0.3 } else { 5.0 + i as f64 * 0.1 }).collect();
        assert!((TightThreshold::default().resolve(&d) - 1.1).abs() < 1e-12);
        // A padded garment (nearest parts 1 cm off): capped at 1.5 cm.
        for x in &mut d {
            *x += 0.7;
        }
        assert!((TightThreshold::default().resolve(&d) - 1.5).abs() < 1e-12);
        assert_eq!(TightThreshold::Fixed { cm: 0.7 }.resolve(&d), 0.7);
    }

    /// A straight seam (a line of 41 vertices, 1 cm apart) whose targets copy a bumpy skin:
    /// smoothed along itself, the bumps go (the target curve's second differences shrink
    /// tenfold), its two ends stay, a rigid shift stays as it is, and targets equal to the
    /// source are left alone.
    #[test]
    fn feature_curves_lose_their_copied_bumps_and_keep_their_ends_and_a_rigid_shift() {
        let source: Vec<DVec3> = (0..41).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
        let edges: Vec<[u32; 2]> = (0..40).map(|i| [i, i + 1]).collect();
        let fabric: Vec<([u32; 2], u32)> = edges.iter().map(|&e| (e, 1)).collect();
        let (tight, outward) = (vec![false; 41], vec![DVec3::ZERO; 41]);
        let shift = DVec3::new(0.5, 2.0, -1.0);
        let bumpy: Vec<DVec3> = source.iter().enumerate().map(|(i, s)| *s + shift + DVec3::Y * if i % 2 == 0 { 0.3 } else { -0.3 }).collect();
        let mut p = bumpy.clone();
        smooth_feature_curves(&mut p, &source, &edges, &fabric, &tight, &outward, 4.0);
        let roughness = |q: &[DVec3]| (1..40).map(|i| (q[i - 1] - 2.0 * q[i] + q[i + 1]).length()).fold(0.0, f64::max);
        assert!(roughness(&p) < 0.1 * roughness(&bumpy), "{} against {}", roughness(&p), roughness(&bumpy));
        assert_eq!((p[0], p[40]), (bumpy[0], bumpy[40]), "the ends keep their targets");
        let mut rigid: Vec<DVec3> = source.iter().map(|s| *s + shift).collect();
        smooth_feature_curves(&mut rigid, &source, &edges, &fabric, &tight, &outward, 4.0);
        assert!(rigid.iter().zip(&source).all(|(p, s)| (*p - *s - shift).length() < 1e-9));
        let mut same = source.clone();
        smooth_feature_curves(&mut same, &source, &edges, &fabric, &tight, &outward, 4.0);
        assert_eq!(same, source);
    }

    #[test]
    fn smoothing_the_tight_targets_keeps_an_affine_map_and_removes_noise() {
        // A 9 × 9 grid (1 cm), its targets an affine map (scaled 0.8, shifted) plus noise on
        // the tight interior; hems (the rim) fixed.
        let k = 9;
        let source: Vec<DVec3> = (0..k * k).map(|i| DVec3::new((i % k) as f64, (i / k) as f64, 0.0)).collect();
        let map = |p: DVec3| p * 0.8 + DVec3::new(3.0, -1.0, 2.0) + DVec3::new(0.0, 0.0, 0.1 * p.x);
        let mut edges = Vec::new();
        for i in 0..k * k {
            let (x, y) = (i % k, i / k);
            if x + 1 < k {
                edges.push(([i as u32, i as u32 + 1], 1));
            }
            if y + 1 < k {
                edges.push(([i as u32, (i + k) as u32], 1));
            }
        }
        let rim: Vec<bool> = (0..k * k).map(|i| i % k == 0 || i % k == k - 1 || i / k == 0 || i / k == k - 1).collect();
        let tight = vec![true; k * k];
        let exact: Vec<DVec3> = source.iter().map(|&p| map(p)).collect();
        // An affine map stays (up to the rim's pull: the rim is exact too).
        let mut p = exact.clone();
        let moved = smooth_tight_targets(&mut p, &source, &tight, &rim, &edges, 3.0);
        assert_eq!(moved.len(), (k - 2) * (k - 2));
        let worst = p.iter().zip(&exact).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
        assert!(worst < 1e-9, "an affine map moved by {worst} cm");
        // Noise on the interior is damped.
        let noisy: Vec<DVec3> = exact.iter().enumerate().map(|(i, &q)| if rim[i] { q } else { q + DVec3::new(0.0, 0.0, if (i % k + i / k) % 2 == 0 { 0.5 } else { -0.5 }) }).collect();
        let mut p = noisy.clone();
        smooth_tight_targets(&mut p, &source, &tight, &rim, &edges, 3.0);
        let error = |q: &[DVec3]| q.iter().zip(&exact).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
        assert!(error(&p) < 0.2 * error(&noisy), "noise {} → {}", error(&noisy), error(&p));
        // Radius 0 and loose vertices: nothing moves.
        let mut q = noisy.clone();
        assert!(smooth_tight_targets(&mut q, &source, &tight, &rim, &edges, 0.0).is_empty());
        assert!(smooth_tight_targets(&mut q, &source, &vec![false; k * k], &rim, &edges, 3.0).is_empty());
        assert_eq!(q, noisy);
    }

    #[test]
    fn small_tight_islands_are_dropped_and_large_ones_kept() {
        // A 10 × 4 strip of unit squares (1 cm), two triangles each. Tight: a 2 × 2 cm
        // block (4 cm²), a single triangle (0.5 cm²) and a triangle touching the block
        // only at a corner (its own piece: pieces join through edges).
        let w = 10;
        let (positions, triangles) = crate::test_support::grid(w, 4);
        let square = |x: usize, y: usize| 2 * (y * w + x);
        let mut tight = vec![false; triangles.len()];
        for (x, y) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            tight[square(x, y)] = true;
            tight[square(x, y) + 1] = true;
        }
        tight[square(6, 2)] = true;
        tight[square(2, 2)] = true; // meets the block at the vertex (2, 2) only
        let islands = tight_islands(&triangles, &positions, &tight);
        let mut areas: Vec<f64> = islands.iter().map(|(_, a)| *a).collect();
        areas.sort_by(f64::total_cmp);
        assert_eq!(areas, vec![0.5, 0.5, 4.0]);
        let before = tight.clone();
        assert_eq!(drop_small_tight_islands(&triangles, &positions, &mut tight, 0.0), 0);
        assert_eq!(tight, before);
        assert_eq!(drop_small_tight_islands(&triangles, &positions, &mut tight, 2.0), 2);
        assert!(!tight[square(6, 2)] && !tight[square(2, 2)]);
        assert_eq!(tight.iter().filter(|&&t| t).count(), 8);
        assert_eq!(drop_small_tight_islands(&triangles, &positions, &mut tight, 5.0), 8);
        assert!(tight.iter().all(|&t| !t));
    }
}
