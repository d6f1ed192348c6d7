//! The per-layer driver and multi-layer processing (paper §5.4).
//!
//! Layers are processed inner to outer. For layer k the "character" is the body plus the
//! already transferred layers < k: on the source side the body and the source layers, on the
//! target side the target body and the *results* of those layers, concatenated into one
//! surface of matching topology. Reference points, offsets, tight distances and collisions
//! use that surface; a skin point on an inner layer corresponds through the layer's own
//! identity (same triangle, same barycentrics on its transferred copy). The body's own rules
//! (single crossing) count body crossings only.
//!
//! Notation: `surface_*` = body followed by inner layers; `body_triangles` = how many of its
//! triangles are the body.

use std::ops::ControlFlow;

use glam::{DVec3, Vec3};

use super::alignment::{rigid_alignment, RigidMap};
use super::collisions::{detect, highest_adjacent_triangle, CollisionConstraint, CollisionSurface};
use super::fit::tight_triangles;
use super::hem::HemTerm;
use super::problem::{refresh_frames, EnergyTerms, Problem, Weights};
use super::proportional_scaling::proportional_scaling;
use super::reference_points::{reference_points, ReferenceSurface};
use super::relative_location::{smooth_frames, Frame};
use super::shape::ShapeTerm;
use super::{
    to_metres, EnergyRecord, LayerResult, Phase, Progress, Timings, TransferError, TransferOptions, TransferResult,
    CorrespondenceKind, INTERNAL_PER_METRE,
};
use crate::character::{Character, Garment};
use crate::correspondence::{Correspondence, SameTopology, SkeletonDriven};
use crate::mesh::{topology, weld, TriMesh};
use crate::skeleton::{matched_bones, Bone, Bones, MatchedBones};
use crate::spatial::Bvh;

const SCALE: f64 = INTERNAL_PER_METRE;

fn check_mesh(mesh: &TriMesh, what: &str) -> Result<(), TransferError> {
    let n = mesh.vertex_count();
    if mesh.triangles.iter().any(|t| t.iter().any(|&i| i as usize >= n)) {
        return Err(TransferError::BadInput(format!("{what}: triangle index out of range")));
    }
    if mesh.positions.iter().any(|p| !p.is_finite()) {
        return Err(TransferError::BadInput(format!("{what}: non-finite vertex position")));
    }
    Ok(())
}

/// The accumulated "character" surface: body + finished layers (source and target side).
/// With the identity correspondence both sides share their triangles; otherwise the target
/// body has its own and only the layers' triangles match.
struct Surfaces {
    /// Identity correspondence (same topology), else skeleton-driven.
    identity: bool,
    /// Skeleton-driven only: where each source body vertex lies on the target body.
    registered: Vec<DVec3>,
    source_positions: Vec<DVec3>,
    source_triangles: Vec<[u32; 3]>,
    target_positions: Vec<DVec3>,
    target_triangles: Vec<[u32; 3]>,
    /// Outward unit normal of each source surface triangle.
    source_outward: Vec<DVec3>,
    /// Finished layers on the target side (positions, triangles, outward winding), for the
    /// inner-layer backstop of the collision test.
    layer_positions: Vec<DVec3>,
    layer_triangles: Vec<[u32; 3]>,
    layer_outward: Vec<bool>,
    /// How many leading triangles are the body, on each side.
    body_triangles: usize,
    target_body_triangles: usize,
}

impl Surfaces {
    fn add_layer(&mut self, source: &[DVec3], target: &[DVec3], triangles: &[[u32; 3]], outward: &[bool]) {
        let source_base = self.source_positions.len() as u32;
        let target_base = self.target_positions.len() as u32;
        self.source_positions.extend_from_slice(source);
        self.target_positions.extend_from_slice(target);
        let layer_base = self.layer_positions.len() as u32;
        self.layer_positions.extend_from_slice(target);
        for (t, o) in triangles.iter().zip(outward) {
            self.layer_triangles.push(t.map(|i| i + layer_base));
            self.layer_outward.push(*o);
            let [a, b, c] = t.map(|i| source[i as usize]);
            let n = (b - a).cross(c - a).normalize_or_zero();
            self.source_outward.push(if *o { n } else { -n });
            self.source_triangles.push(t.map(|i| i + source_base));
            self.target_triangles.push(t.map(|i| i + target_base));
        }
    }

    fn correspondence(&self, target_bones: &[Bone]) -> Box<dyn Correspondence> {
        if self.identity {
            return Box::new(SameTopology {
                target_positions: self.target_positions.clone(),
                triangles: self.target_triangles.clone(),
                target_bones: target_bones.to_vec(),
            });
        }
        let body_vertices = self.target_triangles[..self.target_body_triangles]
            .iter()
            .flat_map(|t| t.iter().copied())
            .max()
            .map(|m| m as usize + 1)
            .unwrap_or(0);
        Box::new(SkeletonDriven {
            target_bones: target_bones.to_vec(),
            registered: self.registered.clone(),
            source_body: self.source_triangles[..self.body_triangles].to_vec(),
            target_body: Bvh::new(
                self.target_positions[..body_vertices.min(self.target_positions.len())].to_vec(),
                self.target_triangles[..self.target_body_triangles].to_vec(),
            ),
            target_surface_positions: self.target_positions.clone(),
            surface_triangles: self.target_triangles.clone(),
            target_body_triangles: self.target_body_triangles,
        })
    }
}

struct Clock(Option<fn() -> f64>);

impl Clock {
    fn now(&self) -> f64 {
        self.0.map(|f| f()).unwrap_or(0.0)
    }
}

pub(super) fn transfer_layers(
    source: &Character,
    target: &Character,
    layers: &[Garment],
    options: &TransferOptions,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<TransferResult, TransferError> {
    let clock = Clock(options.clock);
    let t_start = clock.now();
    if source.body.triangle_count() == 0 {
        return Err(TransferError::NoBody { which: "source" });
    }
    if target.body.triangle_count() == 0 {
        return Err(TransferError::NoBody { which: "target" });
    }
    check_mesh(&source.body, "source body")?;
    check_mesh(&target.body, "target body")?;
    let same_topology = source.body.vertex_count() == target.body.vertex_count() && source.body.triangles == target.body.triangles;
    let identity = match options.correspondence {
        CorrespondenceKind::Auto => same_topology,
        CorrespondenceKind::SameTopology => true,
        CorrespondenceKind::SkeletonDriven => false,
    };
    if identity && !same_topology {
        return Err(TransferError::TopologyMismatch {
            source_vertices: source.body.vertex_count(),
            source_triangles: source.body.triangle_count(),
            target_vertices: target.body.vertex_count(),
            target_triangles: target.body.triangle_count(),
        });
    }
    if options.references.sigma <= 0.0 || !options.alpha_loose.is_finite() || options.alpha_loose < 0.0 {
        return Err(TransferError::BadInput("sigma must be positive and alpha non-negative".into()));
    }
    for (which, ch) in [("source", source), ("target", target)] {
        if ch.skeleton.joints.iter().any(|j| !j.position.is_finite()) {
            return Err(TransferError::BadInput(format!("{which} skeleton: non-finite joint position")));
        }
    }
    // Bones matched by name (same rig) or through the canonical humanoid (`skeleton::humanoid`).
    let MatchedBones { source: source_bones, target: mut target_bones, matching: bone_matching } =
        matched_bones(&source.skeleton, &target.skeleton, &options.bones, SCALE)?;
    if source_bones.is_empty() {
        return Err(TransferError::NoBones);
    }

    // Rigid placement: bring the target into the source frame, transfer, map back.
    let rigid = if options.rigid_alignment {
        let mut s = Vec::new();
        let mut t = Vec::new();
        for (sb, tb) in source_bones.bones.iter().zip(&target_bones) {
            s.push(sb.head);
            s.push(sb.tail);
            t.push(tb.head);
            t.push(tb.tail);
        }
        rigid_alignment(&s, &t, options.rigid_snap_degrees)
    } else {
        RigidMap::IDENTITY
    };
    for b in &mut target_bones {
        b.head = rigid.invert(b.head);
        b.tail = rigid.invert(b.tail);
    }
    let to_source_frame = |p: Vec3| rigid.invert(p.as_dvec3() * SCALE);
    let to_output = |p: DVec3| to_metres(rigid.apply(p));

    let source_body: Vec<DVec3> = source.body.positions.iter().map(|p| p.as_dvec3() * SCALE).collect();
    let target_body: Vec<DVec3> = target.body.positions.iter().map(|&p| to_source_frame(p)).collect();
    let body_sign = if source.body.signed_volume() < 0.0 { -1.0 } else { 1.0 };
    let source_outward: Vec<DVec3> = source
        .body
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| source_body[i as usize]);
            (b - a).cross(c - a).normalize_or_zero() * body_sign
        })
        .collect();
    // The registration of the source body onto the target (skeleton-driven correspondence).
    let registered = if identity {
        Vec::new()
    } else {
        let target_bvh = Bvh::new(target_body.clone(), target.body.triangles.clone());
        SkeletonDriven::new(&source_body, &source.body.triangles, &source_bones.bones, &target_bones, target_bvh).registered
    };
    let mut surfaces = Surfaces {
        identity,
        registered,
        source_positions: source_body,
        source_triangles: source.body.triangles.clone(),
        target_positions: target_body,
        target_triangles: target.body.triangles.clone(),
        source_outward,
        layer_positions: Vec::new(),
        layer_triangles: Vec::new(),
        layer_outward: Vec::new(),
        body_triangles: source.body.triangle_count(),
        target_body_triangles: target.body.triangle_count(),
    };
    let up = options.up.as_dvec3().normalize_or(DVec3::Y);
    // The optimisation runs in the source frame, where `up` is the source's up.
    let up_target = up;
    let mut results = Vec::with_capacity(layers.len());
    let mut timings = Timings::default();
    for (k, garment) in layers.iter().enumerate() {
        let layer = transfer_layer(
            k,
            layers.len(),
            garment,
            &surfaces,
            &source_bones,
            &target_bones,
            options,
            up_target,
            &clock,
            &to_output,
            progress,
        )?;
        let (result, source_pos, target_pos, tris, outward) = layer;
        timings.prepare += result.timings.prepare;
        timings.reference_points += result.timings.reference_points;
        timings.proportional_scaling += result.timings.proportional_scaling;
        timings.optimisation += result.timings.optimisation;
        timings.collisions += result.timings.collisions;
        surfaces.add_layer(&source_pos, &target_pos, &tris, &outward);
        results.push(result);
    }
    timings.total = clock.now() - t_start;
    let done = Progress {
        phase: Phase::Done,
        layer: layers.len(),
        layer_count: layers.len(),
        iteration: 0,
        collision_step: 0,
        positions: &[],
        welded_from: &[],
        energy: EnergyTerms::default(),
        collisions_left: results.iter().map(|r: &LayerResult| r.collisions_left).sum(),
    };
    let _ = progress(&done);
    Ok(TransferResult { layers: results, bone_matching, rest_pose: None, rigid, timings })
}

type LayerOutput = (LayerResult, Vec<DVec3>, Vec<DVec3>, Vec<[u32; 3]>, Vec<bool>);

#[allow(clippy::too_many_arguments)]
fn transfer_layer(
    k: usize,
    layer_count: usize,
    garment: &Garment,
    surfaces: &Surfaces,
    source_bones: &Bones,
    target_bones: &[Bone],
    options: &TransferOptions,
    up: DVec3,
    clock: &Clock,
    to_output: &dyn Fn(DVec3) -> Vec3,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<LayerOutput, TransferError> {
    let mut timings = Timings::default();
    let t0 = clock.now();
    check_mesh(&garment.mesh, &format!("garment {:?}", garment.name))?;
    if garment.mesh.triangle_count() == 0 {
        return Err(TransferError::BadInput(format!("garment {:?} has no triangles", garment.name)));
    }
    if let Some(uv) = &garment.uv {
        if uv.len() != garment.mesh.vertex_count() {
            return Err(TransferError::BadInput(format!("garment {:?}: uv count differs from vertex count", garment.name)));
        }
    }
    let welded = weld(&garment.mesh, garment.uv.as_deref(), options.weld_tolerance);
    let topo = topology(&welded.mesh);
    if !topo.is_edge_manifold() {
        return Err(TransferError::NonManifold { garment: garment.name.clone(), edges: topo.non_manifold_edges });
    }
    let n = welded.mesh.vertex_count();
    let triangles = welded.mesh.triangles.clone();
    let mut feature_vertex = topo.boundary.clone();
    for &v in &welded.seam_vertices {
        feature_vertex[v as usize] = true;
    }
    for &v in &garment.seam_vertices {
        if let Some(&w) = welded.welded_from.get(v as usize) {
            feature_vertex[w as usize] = true;
        }
    }
    let source: Vec<DVec3> = welded.mesh.positions.iter().map(|p| p.as_dvec3() * SCALE).collect();
    let source_bvh = Bvh::new(surfaces.source_positions.clone(), surfaces.source_triangles.clone());
    let target_bvh = Bvh::new(surfaces.target_positions.clone(), surfaces.target_triangles.clone());
    let mut report = |phase: Phase, iteration: usize, step: usize, x: &[DVec3], energy: EnergyTerms, left: usize| {
        let positions: Vec<Vec3> = x.iter().map(|&p| to_output(p)).collect();
        progress(&Progress {
            phase,
            layer: k,
            layer_count,
            iteration,
            collision_step: step,
            positions: &positions,
            welded_from: &welded.welded_from,
            energy,
            collisions_left: left,
        })
    };
    let t1 = clock.now();
    timings.prepare = t1 - t0;

    // §4.1
    if report(Phase::ReferencePoints, 0, 0, &source, EnergyTerms::default(), 0).is_break() {
        return Err(TransferError::Cancelled);
    }
    let surface = ReferenceSurface { bvh: &source_bvh, body_triangles: surfaces.body_triangles };
    let references = reference_points(&source, &surface, source_bones, &options.references).ok_or(TransferError::NoBones)?;
    let t2 = clock.now();
    timings.reference_points = t2 - t1;

    // §4.2
    let correspondence = surfaces.correspondence(target_bones);
    let scaled = proportional_scaling(&references, correspondence.as_ref(), &options.scaling);
    let p_hat: Vec<DVec3> = scaled.iter().map(|s| s.position).collect();
    if p_hat.iter().any(|p| !p.is_finite()) {
        return Err(TransferError::BadInput(format!("garment {:?}: proportional scaling is not finite", garment.name)));
    }
    let mut frames: Vec<Vec<Frame>> = references
        .iter()
        .zip(&scaled)
        .map(|(vr, s)| {
            if options.blend_frames && vr.refs.len() > 1 {
                // One frame from the weighted bone point and bone direction.
                let pb: DVec3 = vr.refs.iter().zip(&s.target_bone_points).map(|(r, &pb)| r.weight * pb).sum();
                let db: DVec3 = vr.refs.iter().map(|r| r.weight * correspondence.bone_direction(r.bone)).sum();
                let db = db.normalize_or(correspondence.bone_direction(vr.primary().bone));
                return vec![Frame::new(s.position, pb, db, 1.0)];
            }
            vr.refs
                .iter()
                .zip(&s.target_bone_points)
                .map(|(r, &pb)| Frame::new(s.position, pb, correspondence.bone_direction(r.bone), r.weight))
                .collect()
        })
        .collect();
    if options.frame_smoothing_cm > 0.0 {
        smooth_frames(&mut frames, &p_hat, &source, &topo.edges, options.frame_smoothing_cm);
    }
    if report(Phase::ProportionalScaling, 0, 0, &p_hat, EnergyTerms::default(), 0).is_break() {
        return Err(TransferError::Cancelled);
    }

    // Tight set F on the source: distances and outward normals against the source surface.
    let mut distances = Vec::with_capacity(n);
    for &p in &source {
        distances.push(source_bvh.closest_point(p).map(|c| c.distance_squared.sqrt()).unwrap_or(f64::INFINITY));
    }
    let mut shape = ShapeTerm::new(&source, &triangles);
    if options.shape_area_weights {
        shape.weight_by_area(&source, &triangles);
    }
    if options.shape_min_stretch > 0.0 {
        shape.set_min_stretch(options.shape_min_stretch * super::shape::grading_scale(&source, &p_hat, &triangles));
    }
    let mut outward_winding = Vec::with_capacity(triangles.len());
    let mut outward_normals = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        let c = (source[tri[0] as usize] + source[tri[1] as usize] + source[tri[2] as usize]) / 3.0;
        let body_n = source_bvh.closest_point(c).map(|cp| surfaces.source_outward[cp.triangle as usize]).unwrap_or(DVec3::ZERO);
        let n = shape.normal[t];
        let outward = n.dot(body_n) >= 0.0;
        outward_winding.push(outward);
        outward_normals.push(if outward { n } else { -n });
    }
    let threshold = options.tight_threshold.resolve(&distances);
    let mut tight_initial = tight_triangles(&triangles, &distances, &outward_normals, up, threshold, options.tight_min_up);
    super::fit::drop_small_tight_islands(&triangles, &source, &mut tight_initial, options.tight_min_island_cm2);
    let t3 = clock.now();
    timings.proportional_scaling = t3 - t2;

    // §5.1–5.2
    let weights = Weights {
        alpha_loose: options.alpha_loose,
        alpha_strong: options.alpha_strong,
        beta: options.beta,
        regularisation: options.regularisation,
    };
    // Beyond the paper: the tight regions' targets smoothed (see `fit::smooth_tight_targets`);
    // `p_hat` itself stays the §4.2 scaling (the proportional baseline).
    let mut targets = p_hat.clone();
    if options.optimise {
        let tight_v = super::fit::tight_vertices(n, &triangles, &tight_initial);
        for v in super::fit::smooth_tight_targets(&mut targets, &source, &tight_v, &feature_vertex, &topo.edges, options.tight_target_smoothing_cm) {
            refresh_frames(&mut frames[v], targets[v]);
        }
    }
    let mut problem =
        Problem::new(triangles.clone(), shape, targets, frames, feature_vertex.clone(), tight_initial.clone(), weights, options.solver, options.low_rank_max_dofs);
    let tight_vertex = problem.tight_vertices();
    problem.hem = HemTerm::new(&topo.boundary_loops, &source, &distances, &tight_vertex, up, &options.hem);
    let mut history = Vec::new();
    let mut iterations = 0;
    if options.optimise {
        let mut cb = |it: usize, e: EnergyTerms, x: &[DVec3]| report(Phase::Optimisation, it, 0, x, e, 0);
        iterations += optimise(&mut problem, options, usize::MAX, 0, 0, &mut history, &mut cb).map_err(|e| e.into_error(k))?.0;
    }
    let t4 = clock.now();
    timings.optimisation = t4 - t3;

    // §5.3
    let body_vertices = surfaces.target_triangles[..surfaces.target_body_triangles]
        .iter()
        .flat_map(|t| t.iter().copied())
        .max()
        .map_or(0, |m| m as usize + 1);
    let target_body_bvh = Bvh::new(
        surfaces.target_positions[..body_vertices].to_vec(),
        surfaces.target_triangles[..surfaces.target_body_triangles].to_vec(),
    );
    let body_sign = if target_body_bvh.winding_number(DVec3::splat(1e9), 2.0).abs() < 0.5 {
        // Orientation from the signed volume of the body.
        let volume: f64 = (0..target_body_bvh.triangles.len())
            .map(|t| {
                let [a, b, c] = target_body_bvh.corners(t);
                a.dot(b.cross(c))
            })
            .sum();
        if volume < 0.0 { -1.0 } else { 1.0 }
    } else {
        1.0
    };
    let layers_bvh = Bvh::new(surfaces.layer_positions.clone(), surfaces.layer_triangles.clone());
    let collision_surface = CollisionSurface {
        bvh: &target_bvh,
        body_triangles: surfaces.target_body_triangles,
        body: Some(&target_body_bvh),
        body_sign,
        layers: (!surfaces.layer_triangles.is_empty()).then_some((&layers_bvh, surfaces.layer_outward.as_slice())),
    };
    let margin = if options.collisions.auto_margin {
        (0.4 * super::fit::quantile(&distances, 0.05)).clamp(0.05, 0.3)
    } else {
        options.collisions.margin_cm
    };
    let mut steps = 0;
    let mut resolved = 0;
    let mut left = 0;
    if options.optimise && options.collisions.enabled {
        let mut best = usize::MAX;
        let mut since_best = 0;
        // Escalation factor of the batch when the loop stalls (see `collisions`).
        let mut escalation = 1usize;
        // Whether the last optimisation ran to its tolerance (see `iterations_per_step`).
        let mut converged = true;
        loop {
            let bone_points: Vec<DVec3> = problem
                .frames
                .iter()
                .map(|f| f.iter().max_by(|a, b| a.weight.total_cmp(&b.weight)).map(|f| f.bone_point).unwrap_or(DVec3::ZERO))
                .collect();
            let found = detect(&problem.x, &bone_points, &collision_surface, margin, up);
            left = found.len();
            let energy_now = problem.energy();
            if report(Phase::Collisions, 0, steps, &problem.x, energy_now, left).is_break() {
                return Err(TransferError::Cancelled);
            }
            if found.is_empty() && !converged && steps < options.collisions.max_steps {
                // The last step's optimisation was cut short: finish it (its iterations
                // numbered on from the step's), then look again.
                let first = history.iter().rev().take_while(|r| r.collision_step == steps).count();
                let mut cb = |it: usize, e: EnergyTerms, x: &[DVec3]| report(Phase::Collisions, it, steps, x, e, left);
                iterations += optimise(&mut problem, options, usize::MAX, steps, first, &mut history, &mut cb).map_err(|e| e.into_error(k))?.0;
                converged = true;
                continue;
            }
            if found.is_empty() || steps >= options.collisions.max_steps {
                break;
            }
            if found.len() < best {
                best = found.len();
                since_best = 0;
            } else {
                since_best += 1;
                if since_best > options.collisions.stall_steps {
                    // Stalled: a wide collision front that two-at-a-time does not shrink.
                    // Escalate the batch (×4) while it is smaller than the front, else stop.
                    let current = options.collisions.batch_size.max(1) * escalation;
                    if options.collisions.escalate_on_stall && current < found.len() {
                        escalation *= 4;
                        since_best = 0;
                        best = found.len();
                    } else {
                        break;
                    }
                }
            }
            let batch = (options.collisions.batch_size.max(1) * escalation)
                .max((options.collisions.batch_fraction * found.len() as f64).ceil() as usize)
                .max(match options.collisions.batch_band_cm {
                    band if band > 0.0 => found.iter().take_while(|c| c.height >= found[0].height - band).count(),
                    _ => 0,
                });
            for c in found.iter().take(batch) {
                problem.p_hat[c.vertex] = c.resolved;
                let ph = c.resolved;
                refresh_frames(&mut problem.frames[c.vertex], ph);
                if options.collisions.constraint == CollisionConstraint::VertexOnly {
                    problem.pinned[c.vertex] = true;
                } else if let Some(t) =
                    highest_adjacent_triangle(c.vertex, &topo.vertex_triangles, &problem.triangles, &problem.x, &problem.tight, up)
                {
                    if options.collisions.constraint == CollisionConstraint::HighestTriangleAtCurrent {
                        let tight_v = problem.tight_vertices();
                        for &v in &problem.triangles[t].clone() {
                            let v = v as usize;
                            if v != c.vertex && !tight_v[v] && !problem.pinned[v] {
                                // Held where it is, or just outside the skin if it collides too.
                                let ph = found.iter().find(|o| o.vertex == v).map(|o| o.resolved).unwrap_or(problem.x[v]);
                                problem.p_hat[v] = ph;
                                refresh_frames(&mut problem.frames[v], ph);
                            }
                        }
                    }
                    problem.tight[t] = true;
                }
                resolved += 1;
            }
            problem.invalidate();
            steps += 1;
            let mut cb = |it: usize, e: EnergyTerms, x: &[DVec3]| report(Phase::Collisions, it, steps, x, e, left);
            let cap = match options.collisions.iterations_per_step { 0 => usize::MAX, c => c };
            let (done, finished) = optimise(&mut problem, options, cap, steps, 0, &mut history, &mut cb).map_err(|e| e.into_error(k))?;
            iterations += done;
            converged = finished;
        }
    }
    let t5 = clock.now();
    timings.collisions = t5 - t4;
    timings.total = t5 - t0;

    let welded_positions: Vec<Vec3> = problem.x.iter().map(|&p| to_output(p)).collect();
    let positions = welded.welded_from.iter().map(|&w| welded_positions[w as usize]).collect();
    let result = LayerResult {
        name: garment.name.clone(),
        positions,
        welded_scaled: p_hat.iter().map(|&p| to_output(p)).collect(),
        welded_source: welded.mesh.positions.clone(),
        welded_positions,
        welded_triangles: triangles.clone(),
        welded_from: welded.welded_from.clone(),
        tight_initial,
        tight_final: problem.tight.clone(),
        tight_threshold: (threshold / SCALE) as f32,
        feature_vertices: feature_vertex,
        primary_bone: references.iter().map(|r| (r.primary().bone, r.primary().tau)).collect(),
        outward_winding: outward_winding.clone(),
        iterations,
        collision_steps: steps,
        collisions_resolved: resolved,
        collisions_left: left,
        factorisations: problem.factorisations(),
        low_rank_updates: problem.low_rank_updates(),
        energy_history: history,
        timings,
    };
    Ok((result, source, problem.x, triangles, outward_winding))
}

enum OptimiseStop {
    Cancelled,
    Solver,
}

impl OptimiseStop {
    fn into_error(self, layer: usize) -> TransferError {
        match self {
            OptimiseStop::Cancelled => TransferError::Cancelled,
            OptimiseStop::Solver => TransferError::Solver { layer },
        }
    }
}

/// Local/global iterations until the relative energy decrease is below the tolerance, at
/// most `cap` (and `max_iterations`), numbered from `first`; the iterations done and whether
/// the tolerance was met.
#[allow(clippy::too_many_arguments)]
fn optimise(
    problem: &mut Problem,
    options: &TransferOptions,
    cap: usize,
    collision_step: usize,
    first: usize,
    history: &mut Vec<EnergyRecord>,
    report: &mut dyn FnMut(usize, EnergyTerms, &[DVec3]) -> ControlFlow<()>,
) -> Result<(usize, bool), OptimiseStop> {
    let mut previous = f64::INFINITY;
    let mut done = 0;
    let limit = options.max_iterations.max(1);
    for it in 0..limit.min(cap.max(1)) {
        let e = problem.iterate().map_err(|_| OptimiseStop::Solver)?;
        history.push(EnergyRecord { collision_step, iteration: first + it, energy: e });
        done = it + 1;
        if report(first + it, e, &problem.x).is_break() {
            return Err(OptimiseStop::Cancelled);
        }
        let decrease = previous - e.total;
        if e.total <= 1e-18 || (previous.is_finite() && decrease <= options.relative_tolerance * previous.abs()) {
            return Ok((done, true));
        }
        previous = e.total;
    }
    Ok((done, done >= limit))
}
