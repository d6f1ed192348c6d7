// Generated from the option schema (crates/job/src/schema.rs); do not edit. To refresh:
// REGRADE_UPDATE_GENERATED=1 cargo test -p regrade-job --test generated_files

/** Every option of a job (`transferGarment({ options })`, `regrade --options`); each is optional. */
export interface JobOptions {
  /** The defaults the other options start from: what measures best, or the paper's procedure (proportional-scaling targets as they are, collisions pinned two at a time, each step to convergence). Options named beside it override it. Default: `"default"`. */
  preset?: 'default' | 'paper';
  /** Which transfer makes the output garment: the paper's method, or one of the baselines (proportional scaling, skinning, axis-aligned scaling). Default: `"regrade"`. */
  method?: 'regrade' | 'proportional' | 'skinning' | 'axis';
  /** Source ↔ target body correspondence: identity for bodies of one topology, else a skeleton-driven registration (`auto`); or force either. Default: `"auto"`. */
  correspondence?: 'auto' | 'same_topology' | 'skeleton_driven';
  /** Re-pose a target whose arms are in another rest pose (T- against A-pose) to the source's for the transfer, and pose the result back. Default: `true`. */
  match_rest_pose?: boolean;
  /** `{ "joint name": "leftUpperArm" }`: humanoid bones (VRM's names) of joints no built-in rig convention names. Default: `{}`. */
  bone_map?: Record<string, string>;
  /** How a vertex's reference bones are weighted: every bone within `tie_ratio` of the best by its score (`scores`), or the paper's best two (`pair`). Default: `"scores"`. */
  reference_blend?: 'scores' | 'pair';
  /** Further reference bones fade in below this ratio of the best bone's score (1 keeps one). Default: `2.0`. */
  tie_ratio?: number;
  /** Weight α of the relative-location term (Eq. 2) on loose interior vertices: how strongly each keeps its place along and around its bone. Default: `0.5`. */
  alpha_loose?: number;
  /** Weight α of the relative-location term on boundaries, seams and tight regions, which keep their place on the body. Default: `1000.0`. */
  alpha_strong?: number;
  /** Radius over which the relative-location frames (bone point and direction) are averaged with their neighbours'; 0 = off. (cm) Default: `4.0`. */
  frame_smoothing_cm?: number;
  /** Weight each triangle's shape term by its source area; `false` is the paper's unweighted sum. Default: `true`. */
  shape_area_weights?: boolean;
  /** The shape term's 2D targets may not compress the fabric below this fraction of the proportional scaling's overall scale; 0 = the paper. Default: `0.5`. */
  shape_min_stretch?: number;
  /** Keep hems that are level on the source level on the target (beyond the paper). Default: `true`. */
  level_hem?: boolean;
  /** Weight of the level-hem term: how strongly neighbouring hem vertices keep their source height difference (cm units). Default: `1000.0`. */
  level_hem_weight?: number;
  /** Hem vertices farther than this from the source body keep their place on the body only horizontally (the level-hem term sets their height). (cm) Default: `0.0`. */
  level_hem_free_beyond_cm?: number;
  /** The global step's sparse solver: Cholesky factorisation reused across iterations, or warm-started preconditioned conjugate gradients. Default: `"cholesky"`. */
  solver?: 'cholesky' | 'cg';
  /** Cholesky: degrees of freedom a low-rank update of the factorisation absorbs before refactorising; 0 = refactorise on every change. Default: `"auto"`. */
  low_rank_max_dofs?: number | 'auto';
  /** Local/global iterations at most per optimisation (before the collisions and after each collision step). Default: `100`. */
  max_iterations?: number;
  /** An optimisation stops when one iteration lowers the energy by less than this fraction. Default: `0.001`. */
  relative_tolerance?: number;
  /** Weight β of the fit term (Eq. 3): how strongly tight regions keep their source distance to the skin. Default: `1000.0`. */
  beta?: number;
  /** Garment triangles closer than this to the source body are tight (§5.2); `auto`: twice the 5th percentile of the garment–body distances plus 0.5 cm, at most 1.5 cm. (cm) Default: `"auto"`. */
  tight_threshold_cm?: number | 'auto';
  /** A tight triangle's outward source normal must have an upward component above this; 0 relaxes only downward-facing regions. Default: `0.0`. */
  tight_min_up?: number;
  /** Pieces of the tight set smaller than this source area (specks where loose fabric touches the body) are loose; 0 keeps every piece. (cm²) Default: `2.0`. */
  tight_min_island_cm2?: number;
  /** Radius over which the tight regions' proportional-scaling targets are smoothed before the optimisation; 0 = off. (cm) Default: `1.0`. */
  tight_target_smoothing_cm?: number;
  /** Radius over which the seam and boundary curves' targets are smoothed along the curves, so graded outlines stay fair; 0 = off. (cm) Default: `4.0`. */
  feature_curve_smoothing_cm?: number;
  /** The loose regions' proportional-scaling targets are smoothed over this many times their distance to the source body (fabric far from the skin does not copy its bulges); 0 = off (the paper). Default: `4.0`. */
  loose_target_smoothing?: number;
  /** The largest radius of the loose target smoothing. (cm) Default: `25.0`. */
  loose_target_smoothing_max_cm?: number;
  /** How a colliding vertex is resolved: a contact plane it may slide along, released when it pulls inward (`contact`), or the paper's pin of its p̂ and highest triangle into F, for good (`pin`). Default: `"contact"`. */
  collision_method?: 'contact' | 'pin';
  /** Colliding vertices constrained per collision step, highest first (2 in the paper); a stalled front escalates it. Default: `2`. */
  collision_batch?: number;
  /** Speed option: constrain at least this fraction of the vertices still colliding per step; 0 = off. Default: `0.0`. */
  collision_batch_fraction?: number;
  /** Every colliding vertex within this height below the highest is constrained in the same step (still top to bottom); 0 = the batch only (the paper). (cm) Default: `3.0`. */
  collision_batch_band_cm?: number;
  /** Iterations after each collision step before detecting again (once nothing collides the optimisation runs to the tolerance and detection looks again); 0 = to the tolerance every step (the paper). Default: `2`. */
  collision_step_iterations?: number;
  /** Collision steps at most per layer. Default: `1000`. */
  max_collision_steps?: number;
  /** Where each panel's flattening starts: the source panel, a conformal map of the graded panel, or both keeping the better (`best`). Default: `"best"`. */
  pattern_start?: 'best' | 'source' | 'lscm';
  /** What each pattern triangle tends to: its source pattern triangle under the garment's in-plane strain (`source`: keeps the ease), or an isometry of the graded garment (`garment`, the paper). Default: `"source"`. */
  pattern_rest?: 'source' | 'garment';
  /** A panel whose L² stretch exceeds this, or that folds, is refined for the least stretch with its seams and area kept; null = never. Default: `1.003`. */
  pattern_stretch_limit?: number | null;
  /** How strongly each graded outline keeps its source outline's turning from edge to edge (scaled by the grading), so that ripples of the 3D result do not become bumps in the pattern; 0 = off. Default: `30.0`. */
  pattern_bend_weight?: number;
  /** Where holding every boundary edge leaves a panel above the limit, hold runs of the boundary of at most a quarter, half and all of this length; 0 = every edge only. (mm) Default: `200.0`. */
  pattern_held_run_mm?: number;
  /** Grade the sewing patterns (§5.5) of garments that have source patterns (UVs) and write the SVG. Default: `true`. */
  patterns?: boolean;
  /** Measure the baselines (proportional scaling, skinning, axis-aligned scaling) beside the result. Default: `true`. */
  baselines?: boolean;
  /** Seam allowance drawn around each SVG panel as its cutting line; 0 = none. (mm) Default: `10.0`. */
  seam_allowance_mm?: number;
  /** Draw the source panels (dashed) under the graded ones in the SVG. Default: `true`. */
  svg_source_overlay?: boolean;
  /** Write the target body into the output glTF too. Default: `false`. */
  include_body?: boolean;
  /** List per garment, in its own vertex order, the tight vertices and those the collision handling constrained (`tight_vertices`, `collision_vertices`). Default: `false`. */
  vertex_flags?: boolean;
  /** Wall-clock budget of the whole job; null = none. (s) Default: `600.0`. */
  time_limit_s?: number | null;
  /** Vertices a file may declare. Default: `2000000`. */
  max_input_vertices?: number;
  /** Triangles a file may declare. Default: `4000000`. */
  max_input_triangles?: number;
  /** Bytes a file may hold and decode to. (MiB) Default: `1024.0`. */
  max_input_mb?: number;
  /** Triangles of one garment layer. Default: `200000`. */
  max_garment_triangles?: number;
}

export type OptionKey = keyof JobOptions;

/** What an option takes: a number in a range (an integer if `integer`), optionally a word or null; a choice; true/false; a map of names. */
export type OptionKind =
  | { type: 'number'; min: number; max: number; integer: boolean; word: string | null; nullable: boolean }
  | { type: 'choice'; choices: readonly string[] }
  | { type: 'bool' }
  | { type: 'map' };

export interface OptionInfo {
  key: OptionKey;
  label: string;
  stage: string;
  unit: string;
  doc: string;
  kind: OptionKind;
  defaultValue: JobOptions[OptionKey];
}

/** The schema, in the README's order. */
export const OPTIONS: readonly OptionInfo[] = [
  { key: 'preset', label: "Preset", stage: "method", unit: '', doc: "The defaults the other options start from: what measures best, or the paper's procedure (proportional-scaling targets as they are, collisions pinned two at a time, each step to convergence). Options named beside it override it.", kind: { type: 'choice', choices: ['default', 'paper'] }, defaultValue: "default" },
  { key: 'method', label: "Method", stage: "method", unit: '', doc: "Which transfer makes the output garment: the paper's method, or one of the baselines (proportional scaling, skinning, axis-aligned scaling).", kind: { type: 'choice', choices: ['regrade', 'proportional', 'skinning', 'axis'] }, defaultValue: "regrade" },
  { key: 'correspondence', label: "Correspondence", stage: "correspondence", unit: '', doc: "Source ↔ target body correspondence: identity for bodies of one topology, else a skeleton-driven registration (`auto`); or force either.", kind: { type: 'choice', choices: ['auto', 'same_topology', 'skeleton_driven'] }, defaultValue: "auto" },
  { key: 'match_rest_pose', label: "Match rest pose", stage: "correspondence", unit: '', doc: "Re-pose a target whose arms are in another rest pose (T- against A-pose) to the source's for the transfer, and pose the result back.", kind: { type: 'bool' }, defaultValue: true },
  { key: 'bone_map', label: "Bone map", stage: "correspondence", unit: '', doc: "`{ \"joint name\": \"leftUpperArm\" }`: humanoid bones (VRM's names) of joints no built-in rig convention names.", kind: { type: 'map' }, defaultValue: {} },
  { key: 'reference_blend', label: "Reference blend", stage: "reference points (§4.1)", unit: '', doc: "How a vertex's reference bones are weighted: every bone within `tie_ratio` of the best by its score (`scores`), or the paper's best two (`pair`).", kind: { type: 'choice', choices: ['scores', 'pair'] }, defaultValue: "scores" },
  { key: 'tie_ratio', label: "Tie ratio", stage: "reference points (§4.1)", unit: '', doc: "Further reference bones fade in below this ratio of the best bone's score (1 keeps one).", kind: { type: 'number', min: 1, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 2.0 },
  { key: 'alpha_loose', label: "Relative location α, loose", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Weight α of the relative-location term (Eq. 2) on loose interior vertices: how strongly each keeps its place along and around its bone.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 0.5 },
  { key: 'alpha_strong', label: "Relative location α, strong", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Weight α of the relative-location term on boundaries, seams and tight regions, which keep their place on the body.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 1000.0 },
  { key: 'frame_smoothing_cm', label: "Frame smoothing", stage: "optimisation (§5.1–5.2)", unit: 'cm', doc: "Radius over which the relative-location frames (bone point and direction) are averaged with their neighbours'; 0 = off.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 4.0 },
  { key: 'shape_area_weights', label: "Area-weighted shape term", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Weight each triangle's shape term by its source area; `false` is the paper's unweighted sum.", kind: { type: 'bool' }, defaultValue: true },
  { key: 'shape_min_stretch', label: "Shape stretch floor", stage: "optimisation (§5.1–5.2)", unit: '', doc: "The shape term's 2D targets may not compress the fabric below this fraction of the proportional scaling's overall scale; 0 = the paper.", kind: { type: 'number', min: 0, max: 1, integer: false, word: null, nullable: false }, defaultValue: 0.5 },
  { key: 'level_hem', label: "Level hems", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Keep hems that are level on the source level on the target (beyond the paper).", kind: { type: 'bool' }, defaultValue: true },
  { key: 'level_hem_weight', label: "Level hem weight", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Weight of the level-hem term: how strongly neighbouring hem vertices keep their source height difference (cm units).", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 1000.0 },
  { key: 'level_hem_free_beyond_cm', label: "Level hem: free beyond", stage: "optimisation (§5.1–5.2)", unit: 'cm', doc: "Hem vertices farther than this from the source body keep their place on the body only horizontally (the level-hem term sets their height).", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 0.0 },
  { key: 'solver', label: "Linear solver", stage: "optimisation (§5.1–5.2)", unit: '', doc: "The global step's sparse solver: Cholesky factorisation reused across iterations, or warm-started preconditioned conjugate gradients.", kind: { type: 'choice', choices: ['cholesky', 'cg'] }, defaultValue: "cholesky" },
  { key: 'low_rank_max_dofs', label: "Low-rank update size", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Cholesky: degrees of freedom a low-rank update of the factorisation absorbs before refactorising; 0 = refactorise on every change.", kind: { type: 'number', min: 0, max: Infinity, integer: true, word: 'auto', nullable: false }, defaultValue: "auto" },
  { key: 'max_iterations', label: "Iterations", stage: "optimisation (§5.1–5.2)", unit: '', doc: "Local/global iterations at most per optimisation (before the collisions and after each collision step).", kind: { type: 'number', min: 0, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 100 },
  { key: 'relative_tolerance', label: "Relative tolerance", stage: "optimisation (§5.1–5.2)", unit: '', doc: "An optimisation stops when one iteration lowers the energy by less than this fraction.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 0.001 },
  { key: 'beta', label: "Fit weight β", stage: "tight regions (§5.2)", unit: '', doc: "Weight β of the fit term (Eq. 3): how strongly tight regions keep their source distance to the skin.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 1000.0 },
  { key: 'tight_threshold_cm', label: "Tight-region threshold", stage: "tight regions (§5.2)", unit: 'cm', doc: "Garment triangles closer than this to the source body are tight (§5.2); `auto`: twice the 5th percentile of the garment–body distances plus 0.5 cm, at most 1.5 cm.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: 'auto', nullable: false }, defaultValue: "auto" },
  { key: 'tight_min_up', label: "Tight upward component", stage: "tight regions (§5.2)", unit: '', doc: "A tight triangle's outward source normal must have an upward component above this; 0 relaxes only downward-facing regions.", kind: { type: 'number', min: -1, max: 1, integer: false, word: null, nullable: false }, defaultValue: 0.0 },
  { key: 'tight_min_island_cm2', label: "Smallest tight piece", stage: "tight regions (§5.2)", unit: 'cm²', doc: "Pieces of the tight set smaller than this source area (specks where loose fabric touches the body) are loose; 0 keeps every piece.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 2.0 },
  { key: 'tight_target_smoothing_cm', label: "Tight target smoothing", stage: "tight regions (§5.2)", unit: 'cm', doc: "Radius over which the tight regions' proportional-scaling targets are smoothed before the optimisation; 0 = off.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 1.0 },
  { key: 'feature_curve_smoothing_cm', label: "Fair seams and hems", stage: "tight regions (§5.2)", unit: 'cm', doc: "Radius over which the seam and boundary curves' targets are smoothed along the curves, so graded outlines stay fair; 0 = off.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 4.0 },
  { key: 'loose_target_smoothing', label: "Loose target smoothing", stage: "tight regions (§5.2)", unit: '', doc: "The loose regions' proportional-scaling targets are smoothed over this many times their distance to the source body (fabric far from the skin does not copy its bulges); 0 = off (the paper).", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 4.0 },
  { key: 'loose_target_smoothing_max_cm', label: "Loose target smoothing radius", stage: "tight regions (§5.2)", unit: 'cm', doc: "The largest radius of the loose target smoothing.", kind: { type: 'number', min: 0.000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000022250738585072014, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 25.0 },
  { key: 'collision_method', label: "Collision method", stage: "collisions (§5.3)", unit: '', doc: "How a colliding vertex is resolved: a contact plane it may slide along, released when it pulls inward (`contact`), or the paper's pin of its p̂ and highest triangle into F, for good (`pin`).", kind: { type: 'choice', choices: ['contact', 'pin'] }, defaultValue: "contact" },
  { key: 'collision_batch', label: "Collision batch", stage: "collisions (§5.3)", unit: '', doc: "Colliding vertices constrained per collision step, highest first (2 in the paper); a stalled front escalates it.", kind: { type: 'number', min: 1, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 2 },
  { key: 'collision_batch_fraction', label: "Collision batch fraction", stage: "collisions (§5.3)", unit: '', doc: "Speed option: constrain at least this fraction of the vertices still colliding per step; 0 = off.", kind: { type: 'number', min: 0, max: 1, integer: false, word: null, nullable: false }, defaultValue: 0.0 },
  { key: 'collision_batch_band_cm', label: "Collision band", stage: "collisions (§5.3)", unit: 'cm', doc: "Every colliding vertex within this height below the highest is constrained in the same step (still top to bottom); 0 = the batch only (the paper).", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 3.0 },
  { key: 'collision_step_iterations', label: "Iterations per collision step", stage: "collisions (§5.3)", unit: '', doc: "Iterations after each collision step before detecting again (once nothing collides the optimisation runs to the tolerance and detection looks again); 0 = to the tolerance every step (the paper).", kind: { type: 'number', min: 0, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 2 },
  { key: 'max_collision_steps', label: "Collision steps", stage: "collisions (§5.3)", unit: '', doc: "Collision steps at most per layer.", kind: { type: 'number', min: 0, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 1000 },
  { key: 'pattern_start', label: "Pattern start", stage: "patterns (§5.5)", unit: '', doc: "Where each panel's flattening starts: the source panel, a conformal map of the graded panel, or both keeping the better (`best`).", kind: { type: 'choice', choices: ['best', 'source', 'lscm'] }, defaultValue: "best" },
  { key: 'pattern_rest', label: "Pattern rest shape", stage: "patterns (§5.5)", unit: '', doc: "What each pattern triangle tends to: its source pattern triangle under the garment's in-plane strain (`source`: keeps the ease), or an isometry of the graded garment (`garment`, the paper).", kind: { type: 'choice', choices: ['source', 'garment'] }, defaultValue: "source" },
  { key: 'pattern_stretch_limit', label: "Pattern stretch limit", stage: "patterns (§5.5)", unit: '', doc: "A panel whose L² stretch exceeds this, or that folds, is refined for the least stretch with its seams and area kept; null = never.", kind: { type: 'number', min: 1, max: Infinity, integer: false, word: null, nullable: true }, defaultValue: 1.003 },
  { key: 'pattern_bend_weight', label: "Pattern outline fairness", stage: "patterns (§5.5)", unit: '', doc: "How strongly each graded outline keeps its source outline's turning from edge to edge (scaled by the grading), so that ripples of the 3D result do not become bumps in the pattern; 0 = off.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 30.0 },
  { key: 'pattern_held_run_mm', label: "Held seam runs", stage: "patterns (§5.5)", unit: 'mm', doc: "Where holding every boundary edge leaves a panel above the limit, hold runs of the boundary of at most a quarter, half and all of this length; 0 = every edge only.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 200.0 },
  { key: 'patterns', label: "Grade patterns", stage: "output", unit: '', doc: "Grade the sewing patterns (§5.5) of garments that have source patterns (UVs) and write the SVG.", kind: { type: 'bool' }, defaultValue: true },
  { key: 'baselines', label: "Baselines", stage: "output", unit: '', doc: "Measure the baselines (proportional scaling, skinning, axis-aligned scaling) beside the result.", kind: { type: 'bool' }, defaultValue: true },
  { key: 'seam_allowance_mm', label: "Seam allowance", stage: "output", unit: 'mm', doc: "Seam allowance drawn around each SVG panel as its cutting line; 0 = none.", kind: { type: 'number', min: 0, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 10.0 },
  { key: 'svg_source_overlay', label: "Source overlay", stage: "output", unit: '', doc: "Draw the source panels (dashed) under the graded ones in the SVG.", kind: { type: 'bool' }, defaultValue: true },
  { key: 'include_body', label: "Include body", stage: "output", unit: '', doc: "Write the target body into the output glTF too.", kind: { type: 'bool' }, defaultValue: false },
  { key: 'vertex_flags', label: "Vertex flags", stage: "output", unit: '', doc: "List per garment, in its own vertex order, the tight vertices and those the collision handling constrained (`tight_vertices`, `collision_vertices`).", kind: { type: 'bool' }, defaultValue: false },
  { key: 'time_limit_s', label: "Time limit", stage: "limits", unit: 's', doc: "Wall-clock budget of the whole job; null = none.", kind: { type: 'number', min: 0.000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000022250738585072014, max: Infinity, integer: false, word: null, nullable: true }, defaultValue: 600.0 },
  { key: 'max_input_vertices', label: "Input vertices", stage: "limits", unit: '', doc: "Vertices a file may declare.", kind: { type: 'number', min: 1, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 2000000 },
  { key: 'max_input_triangles', label: "Input triangles", stage: "limits", unit: '', doc: "Triangles a file may declare.", kind: { type: 'number', min: 1, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 4000000 },
  { key: 'max_input_mb', label: "Input size", stage: "limits", unit: 'MiB', doc: "Bytes a file may hold and decode to.", kind: { type: 'number', min: 0.000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000022250738585072014, max: Infinity, integer: false, word: null, nullable: false }, defaultValue: 1024.0 },
  { key: 'max_garment_triangles', label: "Garment triangles", stage: "limits", unit: '', doc: "Triangles of one garment layer.", kind: { type: 'number', min: 1, max: Infinity, integer: true, word: null, nullable: false }, defaultValue: 200000 },
];
