//! Sanity checks of a job's inputs, after reading and before the transfer. The paper's
//! method assumes a closed body, a manifold garment worn on the source body and characters
//! in one unit; inputs from anywhere break those silently, so they are checked here:
//! - coordinates within 100 km of the origin, each skeleton a forest whose skin influences
//!   name its joints;
//! - the two bodies' sizes (a ratio near 100 is centimetres against metres);
//! - each body is closed: open edges are tolerated (with a warning) while the body still
//!   encloses its skeleton, i.e. the generalized winding number at its joints stays near 1
//!   (a missing patch the size of an eye is fine, a missing half is not);
//! - each garment: degenerate (zero-area) and duplicate triangles are dropped with a
//!   warning (a duplicate makes its edges non-manifold; dropping it repairs that), its size
//!   against the body, whether it starts inside the source body or far from it, and its
//!   triangle count against the limit.
//!
//! Notation: w(q) the winding number of a body at q (`spatial::winding`).

use glam::{DVec3, Vec3};
use regrade_core::mesh::{topology, triangles_wound_against_their_piece, weld, Aabb};
use regrade_core::spatial::Bvh;
use regrade_core::{Character, TransferError, TriMesh};

use crate::JobGarment;
use crate::JobError;

/// Body size ratio beyond which two characters are taken to be in different units.
const MAX_SIZE_RATIO: f64 = 4.0;
/// Median w at the joints below which a body counts as open.
const MIN_ENCLOSURE: f64 = 0.75;
/// Share of garment vertices inside the source body from which the garment is rejected.
const MAX_INSIDE_SHARE: f64 = 0.5;
/// A garment whose nearest vertex is farther than this share of the body size is rejected.
const MAX_GAP_SHARE: f64 = 0.25;
/// At most this many garment vertices are sampled for the placement checks.
const PLACEMENT_SAMPLES: usize = 2000;

fn diagonal(mesh: &TriMesh) -> f64 {
    let b = Aabb::from_points(mesh.positions.iter().copied());
    if b.is_empty() {
        0.0
    } else {
        b.size().length() as f64
    }
}

/// "about 100×: centimetres against metres?" for ratios near a unit conversion.
fn unit_hint(ratio: f64) -> &'static str {
    let near = |factor: f64| (ratio.log10() - factor.log10()).abs() < 0.15;
    if near(100.0) || near(0.01) {
        " (centimetres against metres? glTF is in metres)"
    } else if near(1000.0) || near(0.001) {
        " (millimetres against metres? glTF is in metres)"
    } else if near(39.37) || near(1.0 / 39.37) {
        " (inches against metres? glTF is in metres)"
    } else {
        ""
    }
}

/// Coordinates beyond this (metres) are no model in metres, and overflow squared distances.
const MAX_COORDINATE: f32 = 1e5;

fn check_coordinates(what: &str, mesh: &TriMesh) -> Result<(), JobError> {
    match mesh.positions.iter().find(|p| p.abs().max_element() > MAX_COORDINATE) {
        Some(p) => Err(JobError::Transfer(TransferError::BadInput(format!(
            "{what}: a vertex at ({:.3e}, {:.3e}, {:.3e}) lies beyond {MAX_COORDINATE:.0e} m of the origin; glTF is in metres",
            p.x, p.y, p.z
        )))),
        None => Ok(()),
    }
}

/// The two characters: same unit, closed bodies.
pub(crate) fn check_characters(source: &Character, target: &Character, warnings: &mut Vec<String>) -> Result<(), JobError> {
    check_coordinates("the source body", &source.body)?;
    check_coordinates("the target body", &target.body)?;
    let (s, t) = (diagonal(&source.body), diagonal(&target.body));
    if s > 0.0 && t > 0.0 {
        let ratio = t / s;
        if !(1.0 / MAX_SIZE_RATIO..=MAX_SIZE_RATIO).contains(&ratio) {
            return Err(JobError::ScaleMismatch(format!(
                "the target body is {ratio:.3}× the size of the source body{}: bring both to the same unit",
                unit_hint(ratio)
            )));
        }
    }
    for (which, character) in [("source", source), ("target", target)] {
        check_skeleton(which, character)?;
        check_closed(which, character, warnings)?;
        let height = Aabb::from_points(character.body.positions.iter().copied()).size().max_element();
        if !(0.2..=4.0).contains(&height) {
            warnings.push(format!("the {which} body is {height:.2} m tall: glTF is in metres, is it in another unit?"));
        }
    }
    Ok(())
}

/// A body with faces reversed in part (as a modelling tool leaves them), or wound inward as a
/// whole: its triangles are turned so that every piece is wound one way (the winding of most
/// of its triangles) and the body outward (a positive signed volume), with a warning. Inside
/// tests, skin reference points and contact normals all read the winding.
pub(crate) fn orient_body(which: &str, body: &mut TriMesh, warnings: &mut Vec<String>) {
    let turn = triangles_wound_against_their_piece(&body.triangles);
    let turned = turn_over(&mut body.triangles, &turn);
    if turned > 0 {
        warnings.push(format!("the {which} body: turned over {turned} of its {} triangles, wound against their neighbours", body.triangle_count()));
    }
    if body.signed_volume() < 0.0 {
        body.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        warnings.push(format!("the {which} body is wound inward (its normals point into it): read turned outward"));
    }
}

/// Turns over the triangles `turn` flags; returns how many.
fn turn_over(triangles: &mut [[u32; 3]], turn: &[bool]) -> usize {
    let mut turned = 0;
    for (t, _) in triangles.iter_mut().zip(turn).filter(|(_, &f)| f) {
        t.swap(1, 2);
        turned += 1;
    }
    turned
}

/// Joint parents form a forest and skin influences name existing joints (characters built
/// from flat arrays are not checked by the glTF reader).
fn check_skeleton(which: &str, character: &Character) -> Result<(), JobError> {
    let bad = |message: String| JobError::Transfer(TransferError::BadInput(format!("the {which} character: {message}")));
    let joints = &character.skeleton.joints;
    for joint in joints {
        let (mut at, mut steps) = (joint.parent, 0);
        while let Some(parent) = at {
            steps += 1;
            if parent >= joints.len() || steps > joints.len() {
                return Err(bad(format!("joint '{}' has no root (a cycle or a missing parent)", joint.name)));
            }
            at = joints[parent].parent;
        }
    }
    if let Some(weights) = &character.skin_weights {
        if weights.len() != character.body.vertex_count() {
            return Err(bad(format!("{} skin influences for {} vertices", weights.len(), character.body.vertex_count())));
        }
        if let Some(&(joint, weight)) = weights.iter().flatten().find(|(j, w)| !w.is_finite() || (*w != 0.0 && *j as usize >= joints.len())) {
            return Err(bad(format!("a skin influence (joint {joint}, weight {weight}) is not finite or names a joint past the {} joints", joints.len())));
        }
    }
    Ok(())
}

fn check_closed(which: &str, character: &Character, warnings: &mut Vec<String>) -> Result<(), JobError> {
    let welded = weld(&character.body, None, 1e-5);
    let topo = topology(&welded.mesh);
    let open_edges = topo.edges.iter().filter(|(_, count)| *count == 1).count();
    let non_manifold = match topo.non_manifold_edges {
        0 => String::new(),
        n => format!(" and {n} edges shared by more than two triangles"),
    };
    if open_edges == 0 {
        if topo.non_manifold_edges > 0 {
            warnings.push(format!("the {which} body has {} edges shared by more than two triangles; inside tests near them may be off", topo.non_manifold_edges));
        }
        return Ok(());
    }
    let bvh = Bvh::of_mesh(&character.body);
    let mut enclosure: Vec<f64> = character.skeleton.joints.iter().map(|j| bvh.winding_number(j.position.as_dvec3(), 2.0).abs()).collect();
    enclosure.sort_by(f64::total_cmp);
    let median = enclosure.get(enclosure.len() / 2).copied().unwrap_or(0.0);
    let holes = topo.boundary_loops.len();
    if median < MIN_ENCLOSURE {
        return Err(JobError::OpenBody(format!(
            "the {which} body is not closed: {open_edges} open edges in {holes} holes, and it encloses its skeleton only {:.0}% (winding number at the joints); close the holes",
            median * 100.0
        )));
    }
    warnings.push(format!("the {which} body has {open_edges} open edges in {holes} holes{non_manifold}; inside tests near them may be off"));
    Ok(())
}


/// Texture coordinates' units tried against the 3D garment, per metre.
const UV_UNITS: [(f32, &str); 4] = [(1.0, "metres"), (100.0, "centimetres"), (1000.0, "millimetres"), (39.370_08, "inches")];

/// Reads a garment's texture coordinates in metres: CLO3D and Marvelous Designer export
/// their patterns in centimetres or millimetres. The unit is the one whose scale matches
/// √(UV area / 3D area) within 10 % (a sewing pattern at true scale has the garment's area,
/// give or take its ease); coordinates in no unit (a texture atlas) stay as they are, with a
/// warning, and grading falls back to flattening the graded garment.
pub(crate) fn normalise_uv_unit(garment: &mut JobGarment, warnings: &mut Vec<String>) {
    let Some(uv) = garment.garment.uv.as_mut() else { return };
    let mesh = &garment.garment.mesh;
    let area = mesh.area();
    let uv_area: f64 = mesh.triangles.iter().map(|t| {
        let [a, b, c] = t.map(|v| uv[v as usize].as_dvec2());
        0.5 * (b - a).perp_dot(c - a).abs()
    }).sum();
    if !(area > 0.0 && uv_area > 0.0) {
        return;
    }
    let scale = (uv_area / area).sqrt() as f32;
    match UV_UNITS.iter().find(|(unit, _)| (scale / unit - 1.0).abs() <= 0.1) {
        Some(&(1.0, _)) => {}
        Some(&(unit, name)) => {
            uv.iter_mut().for_each(|t| *t /= unit);
            garment.uv_unit = unit;
            warnings.push(format!("garment '{}': its texture coordinates are in {name}; read as metres for the patterns, written back in {name}", garment.garment.name));
        }
        None => islands_at_true_scale(garment, scale, warnings),
    }
}

/// An island counts as its panel's sewing pattern when, at true scale, its normalised L²
/// stretch against the 3D panel is at most this (the grading's own test, `patterns::grade`).
const ISLAND_MAX_STRETCH: f64 = 1.05;

/// Texture coordinates in no unit: a texture atlas (UV islands packed into [0, 1], each at its
/// own scale, some mirrored) or patterns normalised per panel. The file's coordinates are kept
/// for the output (they map its texture); for the patterns, each island (a panel of the
/// garment split at its UV seams) is brought to true scale on its own, its outline to the
/// length of its 3D boundary, and mirrored back when mirrored. Islands that are then close to their 3D panel are graded
/// from it; the others are not sewing patterns and get none (`patterns_svg` leaves them out).
fn islands_at_true_scale(garment: &mut JobGarment, scale: f32, warnings: &mut Vec<String>) {
    use regrade_core::patterns::{charts::panels, charts::pattern_vertices, seams::boundary_edges, stretch::l2_stretch};
    let Some(uv) = garment.garment.uv.clone() else { return };
    let mesh = &garment.garment.mesh;
    let mut scaled = uv.clone();
    let (mut patterns, mut islands) = (0, 0);
    // Islands on one vertex per UV point, as the grading takes them (a garment written without
    // indices is otherwise one island per triangle).
    let canonical = pattern_vertices(&weld(mesh, None, 0.0).welded_from, &uv);
    let triangles: Vec<[u32; 3]> = mesh.triangles.iter().map(|t| t.map(|v| canonical[v as usize])).collect();
    for panel in panels(mesh.vertex_count(), &triangles) {
        islands += 1;
        let p3: Vec<DVec3> = panel.vertices.iter().map(|&v| mesh.positions[v as usize].as_dvec3()).collect();
        let mut q: Vec<glam::DVec2> = panel.vertices.iter().map(|&v| uv[v as usize].as_dvec2()).collect();
        let signed: f64 = panel.triangles.iter().map(|t| 0.5 * (q[t[1] as usize] - q[t[0] as usize]).perp_dot(q[t[2] as usize] - q[t[0] as usize])).sum();
        // The scale that gives the island's outline its 3D length: the seams are what must
        // match between neighbouring islands (an area scale leaves each panel's ease in its
        // seams, millimetres apart).
        let edges = boundary_edges(&panel.triangles);
        let length = |e: &[u32; 2]| (p3[e[0] as usize].distance(p3[e[1] as usize]), q[e[0] as usize].distance(q[e[1] as usize]));
        let (outline_3d, outline_uv) = edges.iter().map(length).fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        if !(signed.abs() > 0.0 && outline_3d > 0.0 && outline_uv > 0.0) {
            continue;
        }
        let s = outline_3d / outline_uv;
        let mirror = if signed < 0.0 { -1.0 } else { 1.0 };
        q.iter_mut().for_each(|t| *t = glam::DVec2::new(mirror * t.x, t.y) * s);
        let stretch = l2_stretch(&q, &p3, &panel.triangles);
        if stretch.flipped == 0 && stretch.l2_normalised <= ISLAND_MAX_STRETCH {
            patterns += 1;
        }
        for (&v, t) in panel.vertices.iter().zip(&q) {
            scaled[v as usize] = t.as_vec2();
        }
    }
    for (v, &c) in canonical.iter().enumerate() {
        scaled[v] = scaled[c as usize];
    }
    garment.texture_uv = Some(uv);
    garment.garment.uv = Some(scaled);
    let skipped = if patterns < islands {
        format!("; the other {} are not close to developable and get no pattern", islands - patterns)
    } else {
        String::new()
    };
    warnings.push(format!(
        "garment '{}': its texture coordinates are no sewing pattern at true scale (their area is {scale:.3}² of the garment's: a texture atlas?); they are kept for the texture, and {patterns} of its {islands} UV islands, each brought to true scale, are graded as its patterns{skipped}",
        garment.garment.name
    ));
}

/// Drops degenerate and duplicate triangles of a garment (on its welded vertices) and turns
/// over the triangles wound against the rest of their piece.
pub(crate) fn repair_garment(garment: &mut JobGarment, weld_tolerance: f32, warnings: &mut Vec<String>) {
    let mesh = &garment.garment.mesh;
    let welded = weld(mesh, None, weld_tolerance).welded_from;
    let mut seen = std::collections::HashSet::with_capacity(mesh.triangles.len());
    let (mut degenerate, mut duplicate) = (0, 0);
    let mut kept: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .copied()
        .filter(|t| {
            let w = t.map(|v| welded[v as usize]);
            let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
            let longest = (b - a).length_squared().max((c - b).length_squared()).max((a - c).length_squared());
            if w[0] == w[1] || w[1] == w[2] || w[2] == w[0] || (b - a).cross(c - a).length() <= 1e-6 * longest {
                degenerate += 1;
                return false;
            }
            let mut key = w;
            key.sort_unstable();
            if !seen.insert(key) {
                duplicate += 1;
                return false;
            }
            true
        })
        .collect();
    if degenerate + duplicate > 0 {
        warnings.push(format!(
            "garment '{}': dropped {degenerate} degenerate and {duplicate} duplicate triangles",
            garment.garment.name
        ));
    }
    // Triangles wound against their neighbours (a mesh whose faces were reversed in part):
    // turned over, on the welded mesh so that the orientation is one across the seams too.
    let on_welded: Vec<[u32; 3]> = kept.iter().map(|t| t.map(|v| welded[v as usize])).collect();
    let turned = turn_over(&mut kept, &triangles_wound_against_their_piece(&on_welded));
    if turned > 0 {
        warnings.push(format!(
            "garment '{}': turned over {turned} of its {} triangles, wound against their neighbours",
            garment.garment.name,
            kept.len()
        ));
    }
    if degenerate + duplicate + turned > 0 {
        garment.garment.mesh.triangles = kept;
    }
}

/// The size of the largest garment against the body's: a small part (a button) is measured
/// against the garments it belongs with, not alone.
pub(crate) fn largest_garment_ratio(garments: &[JobGarment], body: &TriMesh) -> f64 {
    garments.iter().map(|g| diagonal(&g.garment.mesh)).fold(0.0, f64::max) / diagonal(body).max(f64::MIN_POSITIVE)
}

/// A garment's size and placement against the source body, and its triangle count; `largest`
/// is [`largest_garment_ratio`]: a garment is too small for the unit only when all are.
pub(crate) fn check_garment(garment: &JobGarment, body: &TriMesh, body_bvh: &Bvh, max_triangles: usize, largest: f64) -> Result<(), JobError> {
    let name = &garment.garment.name;
    let mesh = &garment.garment.mesh;
    if mesh.triangle_count() > max_triangles {
        return Err(JobError::TooLarge(format!(
            "garment '{name}' has {} triangles, more than the limit of {max_triangles} (option max_garment_triangles)",
            mesh.triangle_count()
        )));
    }
    check_coordinates(&format!("garment '{name}'"), mesh)?;
    let body_size = diagonal(body);
    let ratio = diagonal(mesh) / body_size.max(f64::MIN_POSITIVE);
    if ratio > MAX_SIZE_RATIO || largest.max(ratio) < 0.01 {
        return Err(JobError::ScaleMismatch(format!(
            "garment '{name}' is {ratio:.3}× the size of the source body{}: bring both to the same unit",
            unit_hint(ratio)
        )));
    }
    let step = (mesh.positions.len() / PLACEMENT_SAMPLES).max(1);
    let samples: Vec<DVec3> = mesh.positions.iter().step_by(step).map(|p: &Vec3| p.as_dvec3()).collect();
    let inside = samples.iter().filter(|&&p| body_bvh.contains(p)).count();
    let share = inside as f64 / samples.len().max(1) as f64;
    if share >= MAX_INSIDE_SHARE {
        return Err(JobError::GarmentInsideBody(format!(
            "garment '{name}' starts inside the source body ({:.0}% of its vertices): it must be worn over the body",
            share * 100.0
        )));
    }
    let gap = samples.iter().filter_map(|&p| body_bvh.closest_point(p)).map(|c| c.distance_squared.sqrt()).fold(f64::INFINITY, f64::min);
    if gap > MAX_GAP_SHARE * body_size {
        return Err(JobError::GarmentFarFromBody(format!(
            "garment '{name}' is {gap:.2} m from the source body at its closest: it must be worn on the source character"
        )));
    }
    Ok(())
}
