// Generated from the report's types (crates/job/src/report.rs); do not edit. To refresh:
// REGRADE_UPDATE_GENERATED=1 cargo test -p regrade-job --test generated_files

/**
 * The whole report of a job (`report.json`).
 */
export type Report = { regrade_version: string, 
/**
 * The method that made the output garment.
 */
method: string, solver: string, 
/**
 * Every option as used (see `options.generated.ts`).
 */
options: import('./options.generated.js').JobOptions, source: CharacterReport, target: CharacterReport, 
/**
 * One per garment layer, inner to outer.
 */
garments: Array<GarmentReport>, bone_matching: BoneMatchingReport, rest_pose: RestPoseReport, timings_ms: JobTimings, 
/**
 * What the input checks noticed and repaired.
 */
warnings: Array<string>, };

export type CharacterReport = { 
/**
 * The body mesh's name.
 */
body: string, 
/**
 * Why that mesh is the body: the only skinned mesh, or the one enclosing the most joints.
 */
body_choice: string, 
/**
 * The character's `extras.id` or `extras.name`.
 */
id: string | null, triangles: number, joints: number, };

/**
 * How the source's bones found the target's.
 */
export type BoneMatchingReport = { "kind": "by_name" } | { "kind": "humanoid", source_convention: string, target_convention: string, };

/**
 * `match_bones`: the matching and the source bones it uses.
 */
export type BoneMatch = { bones: Array<string>, source_joints: number, target_joints: number, } & ({ "kind": "by_name" } | { "kind": "humanoid", source_convention: string, target_convention: string, });

/**
 * Whether the target was re-posed to the source's rest pose (T- against A-pose).
 */
export type RestPoseReport = { reposed: boolean, 
/**
 * The angle between the source's and the target's upper arms before, left and right.
 */
upper_arm_degrees?: [number, number], note?: string, };

export type JobTimings = { 
/**
 * The whole job (needs a clock).
 */
total: number | null, transfer: number, patterns: number | null, };

export type GarmentReport = { name: string, 
/**
 * The glTF objects the garment was sewn from, when more than one.
 */
parts?: Array<string>, triangles: number, vertices: number, iterations: number, collision_steps: number, collisions_resolved: number, collisions_left: number, 
/**
 * Vertices moved straight out of the body as the collision handling's last resort (it
 * stopped with collisions left), and the longest such move in millimetres.
 */
collisions_projected: number, collisions_projected_max_mm: number, factorisations: number, low_rank_updates: number, tight_threshold_mm: number, tight_triangles: number, 
/**
 * The hems' height spread on the source (see `hem_spread_mm`).
 */
source_hem_spread_mm: number, 
/**
 * (collision step, iteration, energy) of every iteration.
 */
energy: Array<[number, number, number]>, timings_ms: LayerTimings, baselines?: Baselines, patterns?: PatternsReport, 
/**
 * With `vertex_flags`: the garment's own vertices of tight triangles (§5.2).
 */
tight_vertices?: Array<number>, 
/**
 * With `vertex_flags`: the vertices of triangles the collision handling made tight (§5.3).
 */
collision_vertices?: Array<number>, 
/**
 * Garment vertices inside the target body (generalized winding number).
 */
penetrating_vertices: number, 
/**
 * Vertices behind an inner garment layer.
 */
behind_inner_layer_vertices: number, 
/**
 * Garment edges crossing the target body's surface (skin showing through between vertices).
 */
intersecting_edges: number, 
/**
 * Body edges crossing the garment's triangles (skin poking through a garment triangle
 * between its vertices); with `intersecting_edges` the complete test of the two surfaces.
 */
body_edges_through: number, 
/**
 * Angle between each triangle's source and result normals, area-weighted, loose triangles.
 */
normal_deviation_deg: MeanP95, 
/**
 * The same over every triangle.
 */
normal_deviation_all_deg: MeanP95, 
/**
 * Along-bone plus around-bone error: an upper bound of the distance.
 */
relative_location_error_mm: MeanMax, relative_location_along_mm: Stats, relative_location_around_mm: Stats, 
/**
 * Change of the tight vertices' distance to the body.
 */
fit_error_mm: MeanMax, 
/**
 * Interior edges whose triangles' normals are more than 90° apart where the source's were within 30°.
 */
folded_edges: number, 
/**
 * The largest triangle stretch (σ₁ of its deformation) over the grading scale √`area_ratio`.
 */
stretch_max: number, 
/**
 * The garment's area over its source area.
 */
area_ratio: number, 
/**
 * The height of each hem's highest vertex over its lowest, the largest over the hems (the
 * garment's lowest boundary loops), in the source's facing; the source's is
 * `source_hem_spread_mm` of the garment.
 */
hem_spread_mm: number, };

/**
 * The metrics of one garment layer's positions: the result's or a baseline's.
 */
export type Metrics = { 
/**
 * Garment vertices inside the target body (generalized winding number).
 */
penetrating_vertices: number, 
/**
 * Vertices behind an inner garment layer.
 */
behind_inner_layer_vertices: number, 
/**
 * Garment edges crossing the target body's surface (skin showing through between vertices).
 */
intersecting_edges: number, 
/**
 * Body edges crossing the garment's triangles (skin poking through a garment triangle
 * between its vertices); with `intersecting_edges` the complete test of the two surfaces.
 */
body_edges_through: number, 
/**
 * Angle between each triangle's source and result normals, area-weighted, loose triangles.
 */
normal_deviation_deg: MeanP95, 
/**
 * The same over every triangle.
 */
normal_deviation_all_deg: MeanP95, 
/**
 * Along-bone plus around-bone error: an upper bound of the distance.
 */
relative_location_error_mm: MeanMax, relative_location_along_mm: Stats, relative_location_around_mm: Stats, 
/**
 * Change of the tight vertices' distance to the body.
 */
fit_error_mm: MeanMax, 
/**
 * Interior edges whose triangles' normals are more than 90° apart where the source's were within 30°.
 */
folded_edges: number, 
/**
 * The largest triangle stretch (σ₁ of its deformation) over the grading scale √`area_ratio`.
 */
stretch_max: number, 
/**
 * The garment's area over its source area.
 */
area_ratio: number, 
/**
 * The height of each hem's highest vertex over its lowest, the largest over the hems (the
 * garment's lowest boundary loops), in the source's facing; the source's is
 * `source_hem_spread_mm` of the garment.
 */
hem_spread_mm: number, };

export type MeanP95 = { mean: number, p95: number, };

export type MeanMax = { mean: number, max: number, };

export type Stats = { mean: number, p95: number, max: number, };

/**
 * Per-phase durations of a layer, ms.
 */
export type LayerTimings = { init: number, scaling: number, optimisation: number, collisions: number, total: number, };

export type Baselines = { proportional: Metrics, skinning: Metrics, axis: Metrics, };

export type PatternsReport = { pieces: number, l2_stretch_max: number, seam_length_mismatch_mm_max: number, seam_drift_mm_max: number, panels: Array<PanelReport>, seams: Array<SeamReport>, };

export type PanelReport = { index: number, vertices: number, triangles: number, 
/**
 * L² stretch of the pattern against the graded garment, normalised for area (1 = isometric).
 */
l2_stretch: number, l2_stretch_true_scale: number, area_ratio_to_garment: number, flipped_triangles: number, area_m2: number, perimeter_m: number, area_change: number | null, perimeter_change: number | null, arap_iterations: number, least_stretch_iterations: number | null, least_stretch_held_run_mm: number | null, relative_to_source: boolean, 
/**
 * Intrinsic curvature of the graded 3D panel: no flattening removes it.
 */
angle_defect_max_deg: number | null, angle_defect_max_vertex: number | null, };

export type SeamReport = { id: number, panels: [number, number], lengths_mm: [number, number], mismatch_mm: number, drift_mm: number, };
