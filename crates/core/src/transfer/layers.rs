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
use super::collisions::{resolve_collisions, CollisionOutcome, CollisionSurface};
use super::fit::{tight_set, TightSet};
use super::prepare::{check_mesh, prepare_garment, PreparedGarment};
use super::problem::{optimise, EnergyTerms, LayerProblem, Problem};
use super::proportional_scaling::proportional_scaling;
use super::reference_points::{reference_points, ReferenceSurface, VertexReferences};
use super::relative_location::{scaled_frames, smooth_frames};
use super::shape::ShapeTerm;
use super::sheets::{keep_sheets_apart, sheet_pairs};
use super::{to_metres, CorrespondenceKind, EnergyRecord, LayerResult, Phase, Progress, Timings, TransferError, TransferOptions, TransferResult, INTERNAL_PER_METRE};
use crate::character::{Character, Garment};
use crate::correspondence::{Correspondence, SameTopology, SkeletonDriven};
use crate::mesh::{signed_volume, Welded};
use crate::skeleton::{matched_bones, Bone, Bones, MatchedBones};
use crate::spatial::Bvh;

const SCALE: f64 = INTERNAL_PER_METRE;

/// The thickest two plies of one garment kept in order (`sheets`), metres.
const MAX_SHEET_THICKNESS_M: f64 = 0.015;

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

    /// The target body alone, without the finished layers.
    fn target_body_bvh(&self) -> Bvh {
        let body = &self.target_triangles[..self.target_body_triangles];
        let vertices = body.iter().flat_map(|t| t.iter().copied()).max().map_or(0, |m| m as usize + 1);
        Bvh::new(self.target_positions[..vertices.min(self.target_positions.len())].to_vec(), body.to_vec())
    }

    /// The target body alone and the finished layers alone, for the collision backstops.
    fn collision_bvhs(&self) -> CollisionBvhs {
        let body = self.target_body_bvh();
        // A body whose far point has winding 0 is closed: orient it by its signed volume.
        let body_sign = if body.winding_number(DVec3::splat(1e9), 2.0).abs() < 0.5 {
            if signed_volume((0..body.triangles.len()).map(|t| body.corners(t))) < 0.0 { -1.0 } else { 1.0 }
        } else {
            1.0
        };
        let layers = Bvh::new(self.layer_positions.clone(), self.layer_triangles.clone());
        CollisionBvhs { body, body_sign, layers }
    }

    fn correspondence(&self, target_bones: &[Bone]) -> Box<dyn Correspondence> {
        if self.identity {
            return Box::new(SameTopology {
                target_positions: self.target_positions.clone(),
                triangles: self.target_triangles.clone(),
                target_bones: target_bones.to_vec(),
            });
        }
        Box::new(SkeletonDriven {
            target_bones: target_bones.to_vec(),
            registered: self.registered.clone(),
            source_body: self.source_triangles[..self.body_triangles].to_vec(),
            target_body: self.target_body_bvh(),
            target_surface_positions: self.target_positions.clone(),
            surface_triangles: self.target_triangles.clone(),
            target_body_triangles: self.target_body_triangles,
        })
    }
}

/// The BVHs of the collision test that only one layer needs.
struct CollisionBvhs {
    body: Bvh,
    body_sign: f64,
    layers: Bvh,
}

impl CollisionBvhs {
    /// The collision surface: `target` (body and finished layers) with these backstops.
    fn surface<'a>(&'a self, target: &'a Bvh, surfaces: &'a Surfaces) -> CollisionSurface<'a> {
        CollisionSurface {
            bvh: target,
            body_triangles: surfaces.target_body_triangles,
            body: Some(&self.body),
            body_sign: self.body_sign,
            layers: (!surfaces.layer_triangles.is_empty()).then_some((&self.layers, surfaces.layer_outward.as_slice())),
        }
    }
}

struct Clock(Option<fn() -> f64>);

impl Clock {
    fn now(&self) -> f64 {
        self.0.map(|f| f()).unwrap_or(0.0)
    }
}

/// Checks the two characters; whether their bodies correspond by identity (same topology).
fn check_characters(source: &Character, target: &Character, options: &TransferOptions) -> Result<bool, TransferError> {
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
    Ok(identity)
}

/// The rigid placement of the target's bones against the source's (see `alignment`); the
/// target bones are brought into the source frame.
fn rigid_placement(source_bones: &Bones, target_bones: &mut [Bone], options: &TransferOptions) -> RigidMap {
    let rigid = if options.rigid_alignment {
        let mut s = Vec::new();
        let mut t = Vec::new();
        for (sb, tb) in source_bones.bones.iter().zip(target_bones.iter()) {
            s.push(sb.head);
            s.push(sb.tail);
            t.push(tb.head);
            t.push(tb.tail);
        }
        rigid_alignment(&s, &t, options.rigid_snap_degrees)
    } else {
        RigidMap::IDENTITY
    };
    for b in target_bones.iter_mut() {
        b.head = rigid.invert(b.head);
        b.tail = rigid.invert(b.tail);
    }
    rigid
}

impl Surfaces {
    /// The bodies alone, internal units, the target in the source frame.
    fn of_bodies(source: &Character, target: &Character, identity: bool, rigid: &RigidMap, source_bones: &Bones, target_bones: &[Bone]) -> Surfaces {
        let source_body: Vec<DVec3> = source.body.positions.iter().map(|p| p.as_dvec3() * SCALE).collect();
        let target_body: Vec<DVec3> = target.body.positions.iter().map(|p| rigid.invert(p.as_dvec3() * SCALE)).collect();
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
            SkeletonDriven::new(&source_body, &source.body.triangles, &source_bones.bones, target_bones, target_bvh).registered
        };
        Surfaces {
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
        }
    }
}

/// §5.4: the layers inner to outer, each on the body and the layers already transferred.
pub(super) fn transfer_layers(
    source: &Character,
    target: &Character,
    layers: &[Garment],
    options: &TransferOptions,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<TransferResult, TransferError> {
    let clock = Clock(options.clock);
    let t_start = clock.now();
    let identity = check_characters(source, target, options)?;
    // Bones matched by name (same rig) or through the canonical humanoid (`skeleton::humanoid`).
    let MatchedBones { source: source_bones, target: mut target_bones, matching: bone_matching } =
        matched_bones(&source.skeleton, &target.skeleton, &options.bones, SCALE)?;
    if source_bones.is_empty() {
        return Err(TransferError::NoBones);
    }
    // Rigid placement: bring the target into the source frame, transfer, map back.
    let rigid = rigid_placement(&source_bones, &mut target_bones, options);
    let to_output = |p: DVec3| to_metres(rigid.apply(p));
    let mut surfaces = Surfaces::of_bodies(source, target, identity, &rigid, &source_bones, &target_bones);
    // The optimisation runs in the source frame, where `up` is the source's up.
    let up = options.up.as_dvec3().normalize_or(DVec3::Y);
    let mut results = Vec::with_capacity(layers.len());
    let mut timings = Timings::default();
    for (k, garment) in layers.iter().enumerate() {
        let ctx = LayerContext {
            layer_count: layers.len(),
            surfaces: &surfaces,
            source_bones: &source_bones,
            target_bones: &target_bones,
            options,
            up,
            clock: &clock,
            to_output: &to_output,
        };
        let (result, source_pos, target_pos, tris, outward) = transfer_layer(k, garment, &ctx, progress)?;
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
        total_iterations: results.iter().map(|r: &LayerResult| r.iterations).sum(),
        collisions_left: results.iter().map(|r: &LayerResult| r.collisions_left).sum(),
        collision_steps_left: Some(0),
    };
    let _ = progress(&done);
    let registered_body = (!surfaces.identity).then(|| surfaces.registered.iter().map(|&p| to_output(p)).collect());
    Ok(TransferResult { layers: results, bone_matching, rest_pose: None, rigid, timings, registered_body })
}

/// A finished layer: its result, and its source and target positions, triangles and
/// outward winding for the surface of the next layers.
type LayerOutput = (LayerResult, Vec<DVec3>, Vec<DVec3>, Vec<[u32; 3]>, Vec<bool>);

/// What every layer of one transfer shares.
struct LayerContext<'a> {
    layer_count: usize,
    surfaces: &'a Surfaces,
    source_bones: &'a Bones,
    target_bones: &'a [Bone],
    options: &'a TransferOptions,
    up: DVec3,
    clock: &'a Clock,
    to_output: &'a dyn Fn(DVec3) -> Vec3,
}

/// The collision steps still to come, estimated from the rate so far: `first` collisions at
/// the first detection, `left` now, after `step` steps; `None` before there is a rate.
fn steps_left_estimate(first: usize, left: usize, step: usize) -> Option<usize> {
    match left {
        0 => Some(0),
        _ if step == 0 || first <= left => None,
        _ => Some((left * step).div_ceil(first - left)),
    }
}

/// One layer through the stages of the paper: prepare → §4.1 reference points → §4.2
/// proportional scaling → §5.2 tight set → §5.1–5.2 optimisation → §5.3 collisions.
fn transfer_layer(
    k: usize,
    garment: &Garment,
    ctx: &LayerContext<'_>,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<LayerOutput, TransferError> {
    let (options, surfaces, clock) = (ctx.options, ctx.surfaces, ctx.clock);
    let mut timings = Timings::default();
    let t0 = clock.now();
    let prepared = prepare_garment(garment, options.weld_tolerance)?;
    let (source, triangles) = (&prepared.source, &prepared.welded.mesh.triangles);
    let source_bvh = Bvh::new(surfaces.source_positions.clone(), surfaces.source_triangles.clone());
    let target_bvh = Bvh::new(surfaces.target_positions.clone(), surfaces.target_triangles.clone());
    // The collisions found at the first detection, for the estimate of the steps left.
    let mut first_found: Option<usize> = None;
    let mut report = |phase: Phase, iteration: usize, total_iterations: usize, step: usize, x: &[DVec3], energy: EnergyTerms, left: usize| {
        let positions: Vec<Vec3> = x.iter().map(|&p| (ctx.to_output)(p)).collect();
        let welded_from = &prepared.welded.welded_from;
        let collision_steps_left = match phase {
            Phase::Collisions => {
                let first = *first_found.get_or_insert(left);
                steps_left_estimate(first, left, step)
            }
            _ => None,
        };
        progress(&Progress { phase, layer: k, layer_count: ctx.layer_count, iteration, total_iterations, collision_step: step, positions: &positions, welded_from, energy, collisions_left: left, collision_steps_left })
    };
    let cancelled = |flow: ControlFlow<()>| if flow.is_break() { Err(TransferError::Cancelled) } else { Ok(()) };
    let t1 = clock.now();
    timings.prepare = t1 - t0;

    cancelled(report(Phase::ReferencePoints, 0, 0, 0, source, EnergyTerms::default(), 0))?;
    let surface = ReferenceSurface { bvh: &source_bvh, body_triangles: surfaces.body_triangles };
    let references = reference_points(source, &surface, ctx.source_bones, &options.references).ok_or(TransferError::NoBones)?;
    let t2 = clock.now();
    timings.reference_points = t2 - t1;

    let correspondence = surfaces.correspondence(ctx.target_bones);
    let scaled = proportional_scaling(&references, correspondence.as_ref(), &options.scaling);
    let p_hat: Vec<DVec3> = scaled.iter().map(|s| s.position).collect();
    if p_hat.iter().any(|p| !p.is_finite()) {
        return Err(TransferError::BadInput(format!("garment {:?}: proportional scaling is not finite", garment.name)));
    }
    let mut frames = scaled_frames(&references, &scaled, correspondence.as_ref());
    if options.frame_smoothing_cm > 0.0 {
        smooth_frames(&mut frames, &p_hat, source, &prepared.topology.edges, options.frame_smoothing_cm);
    }
    cancelled(report(Phase::ProportionalScaling, 0, 0, 0, &p_hat, EnergyTerms::default(), 0))?;
    let shape = ShapeTerm::for_layer(source, triangles, &p_hat, options.shape_area_weights, options.shape_min_stretch);
    let tight = tight_set(source, triangles, &shape.normal, &source_bvh, &surfaces.source_outward, ctx.up, options);
    let t3 = clock.now();
    timings.proportional_scaling = t3 - t2;

    let layer_problem = LayerProblem {
        source,
        triangles,
        shape,
        p_hat: &p_hat,
        frames,
        feature_vertex: &prepared.feature_vertex,
        tight: &tight.tight,
        distances: &tight.distances,
        topology: &prepared.topology,
        seam_edges: &prepared.welded.seam_edges,
        up: ctx.up,
    };
    let mut problem = Problem::for_layer(layer_problem, options);
    let mut history = Vec::new();
    let mut iterations = 0;
    if options.optimise {
        let mut cb = |it: usize, total: usize, e: EnergyTerms, x: &[DVec3]| report(Phase::Optimisation, it, total, 0, x, e, 0);
        iterations += optimise(&mut problem, options, usize::MAX, 0, 0, &mut history, &mut cb).map_err(|e| e.into_error(k))?.0;
    }
    let t4 = clock.now();
    timings.optimisation = t4 - t3;

    let mut collisions = CollisionOutcome::default();
    if options.optimise && options.collisions.enabled {
        let bvhs = surfaces.collision_bvhs();
        let surface = bvhs.surface(&target_bvh, surfaces);
        let margin = options.collisions.margin(&tight.distances);
        let vertex_triangles = &prepared.topology.vertex_triangles;
        // The plies of a thickened or folded garment, paired on the source (`sheets`).
        let pairs = sheet_pairs(source, triangles, &source_bvh, MAX_SHEET_THICKNESS_M * SCALE);
        collisions = resolve_collisions(&mut problem, &surface, vertex_triangles, margin, ctx.up, options, &pairs, &mut history, &mut report)
            .map_err(|e| e.into_error(k))?;
        iterations += collisions.iterations;
        keep_sheets_apart(&mut problem.x, triangles, &pairs);
    }
    let t5 = clock.now();
    timings.collisions = t5 - t4;
    timings.total = t5 - t0;

    let counts = LayerCounts { iterations, collisions, factorisations: problem.factorisations(), low_rank_updates: problem.low_rank_updates() };
    let solved = SolvedLayer { name: garment.name.clone(), prepared, p_hat, references, tight, x: problem.x, tight_final: problem.tight, contact_vertices: problem.contacted, history, counts, timings };
    Ok(solved.into_output(ctx.to_output))
}

/// The counters of a layer's optimisation.
struct LayerCounts {
    iterations: usize,
    collisions: CollisionOutcome,
    factorisations: usize,
    low_rank_updates: usize,
}

/// A layer after §5.3, internal units.
struct SolvedLayer {
    name: String,
    prepared: PreparedGarment,
    p_hat: Vec<DVec3>,
    references: Vec<VertexReferences>,
    tight: TightSet,
    x: Vec<DVec3>,
    tight_final: Vec<bool>,
    contact_vertices: Vec<bool>,
    history: Vec<EnergyRecord>,
    counts: LayerCounts,
    timings: Timings,
}

impl SolvedLayer {
    /// The layer's result in metres and the target frame, and what the next layers need.
    fn into_output(self, to_output: &dyn Fn(DVec3) -> Vec3) -> LayerOutput {
        let SolvedLayer { name, prepared, p_hat, references, tight, x, tight_final, contact_vertices, history, counts, timings } = self;
        let welded_positions: Vec<Vec3> = x.iter().map(|&p| to_output(p)).collect();
        let Welded { mesh: welded_mesh, welded_from, .. } = prepared.welded;
        let result = LayerResult {
            name,
            positions: welded_from.iter().map(|&w| welded_positions[w as usize]).collect(),
            welded_scaled: p_hat.iter().map(|&p| to_output(p)).collect(),
            welded_source: welded_mesh.positions,
            welded_positions,
            welded_triangles: welded_mesh.triangles.clone(),
            welded_from,
            tight_initial: tight.tight,
            tight_final,
            contact_vertices,
            tight_threshold: (tight.threshold / SCALE) as f32,
            feature_vertices: prepared.feature_vertex,
            primary_bone: references.iter().map(|r| (r.primary().bone, r.primary().tau)).collect(),
            outward_winding: tight.outward_winding.clone(),
            iterations: counts.iterations,
            collision_steps: counts.collisions.steps,
            collisions_resolved: counts.collisions.resolved,
            collisions_left: counts.collisions.left,
            collisions_projected: counts.collisions.projected,
            collisions_projected_max: (counts.collisions.projected_max / SCALE) as f32,
            factorisations: counts.factorisations,
            low_rank_updates: counts.low_rank_updates,
            settled_after_posing: None,
            energy_history: history,
            timings,
        };
        (result, prepared.source, x, welded_mesh.triangles, tight.outward_winding)
    }
}
