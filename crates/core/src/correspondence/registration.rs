//! Registration of the source body onto the target body, driven by the skeleton: where
//! every source body vertex lies on the target (beyond the paper; the dense
//! cross-parameterization it assumes given, §3.2, built for bodies of any topology).
//!
//! 1. Skeleton start: each source vertex x is carried by its nearest source bone i to the
//!    matching target bone: T_i(x) = h_t + R_i(k_i·a·â_s + r), with a the part of x − h_s
//!    along the source bone direction â_s (scaled by the length ratio k_i = L_t/L_s within
//!    the bone, shifted beyond its ends), r the radial part, R_i the shortest-arc rotation
//!    between the bones' directions. Bones split the body into pieces that fit roughly.
//! 2. Smoothed attraction: `ROUNDS` times, every image p̂_v moves onto the target surface,
//!    along the line from its bone through it (the crossing nearest p̂_v, the direction
//!    a ray from the bone keeps), or to its closest target point when that crossing is
//!    much farther (a neighbouring limb); the displacements are smoothed over the source
//!    mesh (Jacobi Laplacian smoothing, half the passes each round) before they apply.
//!    Surface points whose normal faces away from the image's normal attract nothing;
//!    their neighbours' smoothed displacement carries them.
//! 3. Every image is projected onto the target surface.
//!
//! The smoothing keeps the arrangement of the skeleton start, so a point keeps its place
//! relative to the bones, while the attraction removes the radial misfit; unlike plain rays
//! from the bones it does not hit the wrong limb. Its agreement with the barycentric identity
//! on same-topology pairs is checked by `crates/job/tests/correspondence_agreement.rs`.
//!
//! Notation: x source vertex, p̂_v its image, T_i bone transform, h/â/L bone head,
//! direction, length (s source, t target).

use glam::{DQuat, DVec3};

use crate::skeleton::Bone;
use crate::spatial::Bvh;

/// Rounds of attraction and the smoothing passes of the first; later rounds halve them.
const ROUNDS: usize = 8;
const FIRST_SMOOTHING_PASSES: usize = 64;
/// A closest point attracts only when its normal and the image's agree this much.
const NORMAL_AGREEMENT: f64 = 0.3;
/// Half length of the radial search line around an image (internal unit, cm).
const RADIAL_REACH: f64 = 10.0;
/// A radial crossing may be this much (cm) beyond twice the closest-point distance.
const RADIAL_SLACK: f64 = 1.0;

/// T_i(x) of the module header.
fn carry(x: DVec3, source: &Bone, target: &Bone) -> DVec3 {
    let (a_s, a_t) = (source.direction(), target.direction());
    let (l_s, l_t) = (source.length(), target.length());
    let u = x - source.head;
    let along = u.dot(a_s);
    let radial = u - along * a_s;
    let along_target = if along < 0.0 {
        along
    } else if along > l_s {
        l_t + (along - l_s)
    } else if l_s > 0.0 {
        along * l_t / l_s
    } else {
        along
    };
    let rotation = if a_s.length_squared() > 0.0 && a_t.length_squared() > 0.0 { DQuat::from_rotation_arc(a_s, a_t) } else { DQuat::IDENTITY };
    target.head + rotation * (along_target * a_s + radial)
}

fn vertex_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    crate::mesh::vertex_normals(positions, triangles, DVec3::ZERO)
}

/// The image of every source body vertex on the target body (`target`'s surface). Source
/// and target bones are parallel lists; each body's winding is read from its volume sign.
pub fn register_body(source_positions: &[DVec3], source_triangles: &[[u32; 3]], source_bones: &[Bone], target_bones: &[Bone], target: &Bvh) -> Vec<DVec3> {
    let n = source_positions.len();
    if source_bones.is_empty() || target.is_empty() || source_bones.len() != target_bones.len() {
        return source_positions.to_vec();
    }
    // 1. Skeleton start, remembering each vertex's bone.
    let mut bone_of = vec![0usize; n];
    let mut image: Vec<DVec3> = source_positions
        .iter()
        .enumerate()
        .map(|(v, &x)| {
            let nearest = source_bones
                .iter()
                .enumerate()
                .map(|(i, b)| (i, b.closest_point(x).1.distance_squared(x)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0, |(i, _)| i);
            bone_of[v] = nearest;
            carry(x, &source_bones[nearest], &target_bones[nearest])
        })
        .collect();
    // Vertex neighbours of the source mesh.
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in source_triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if !neighbours[a as usize].contains(&b) {
                neighbours[a as usize].push(b);
            }
            if !neighbours[b as usize].contains(&a) {
                neighbours[b as usize].push(a);
            }
        }
    }
    let target_normal = |triangle: u32| {
        let [a, b, c] = target.corners(triangle as usize);
        (b - a).cross(c - a).normalize_or_zero()
    };
    // Winding of both sides, so normals compare as outward normals.
    let volume_sign = |positions: &dyn Fn(u32) -> DVec3, triangles: &[[u32; 3]]| {
        let v: f64 = triangles.iter().map(|t| positions(t[0]).dot(positions(t[1]).cross(positions(t[2])))).sum();
        if v < 0.0 { -1.0 } else { 1.0 }
    };
    let source_sign = volume_sign(&|i| source_positions[i as usize], source_triangles);
    let target_sign = volume_sign(&|i| target.positions[i as usize], &target.triangles);
    // 2. Smoothed closest-point attraction.
    let mut displacement = vec![DVec3::ZERO; n];
    let mut smoothed = vec![DVec3::ZERO; n];
    let mut hits = Vec::new();
    for round in 0..ROUNDS {
        let normals = vertex_normals(&image, source_triangles);
        for v in 0..n {
            let agrees = |triangle: u32| (target_sign * target_normal(triangle)).dot(source_sign * normals[v]) > NORMAL_AGREEMENT;
            // Along the line from the bone through the image: the crossing nearest the image.
            let axis_point = target_bones[bone_of[v]].closest_point(image[v]).1;
            let radial = (image[v] - axis_point).normalize_or_zero();
            target.segment_hits_into(image[v] - radial * RADIAL_REACH, image[v] + radial * RADIAL_REACH, 1e-9, &mut hits);
            let along = hits.iter().filter(|h| agrees(h.triangle)).min_by(|a, b| (a.s - 0.5).abs().total_cmp(&(b.s - 0.5).abs()));
            let closest = target.closest_point(image[v]).filter(|cp| agrees(cp.triangle));
            let nearest = closest.map_or(f64::INFINITY, |cp| cp.distance_squared.sqrt());
            displacement[v] = match (along, closest) {
                // The radial crossing unless it is much farther than the closest point (a
                // crossing on a neighbouring limb).
                (Some(h), _) if radial != DVec3::ZERO && ((h.s - 0.5).abs() * 2.0 * RADIAL_REACH) <= 2.0 * nearest + RADIAL_SLACK => {
                    radial * (h.s - 0.5) * 2.0 * RADIAL_REACH
                }
                (_, Some(cp)) => cp.point - image[v],
                _ => DVec3::ZERO,
            };
        }
        for _ in 0..(FIRST_SMOOTHING_PASSES >> round) {
            for v in 0..n {
                let around = &neighbours[v];
                smoothed[v] = if around.is_empty() {
                    displacement[v]
                } else {
                    0.5 * displacement[v] + 0.5 * around.iter().map(|&u| displacement[u as usize]).sum::<DVec3>() / around.len() as f64
                };
            }
            std::mem::swap(&mut displacement, &mut smoothed);
        }
        for v in 0..n {
            image[v] += displacement[v];
        }
    }
    // 3. Onto the surface.
    image.iter().map(|&p| target.closest_point(p).map_or(p, |cp| cp.point)).collect()
}
