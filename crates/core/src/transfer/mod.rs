//! The transfer pipeline (paper §4–§5.4): reference points → proportional scaling →
//! as-2D-as-possible optimisation with relative location and fit → collisions, layer by
//! layer from the inside out.
//!
//! Entry point: [`transfer`]. Inputs are in metres (glTF). Internally everything runs in
//! **centimetres**: the weights α = 0.5 / 1000 and β = 1000 balance squared lengths against a
//! dimensionless gradient residual, so they depend on the length unit
//! (docs/decisions/0001-centimetres-and-the-weights-alpha-beta.md). All weights are in
//! [`TransferOptions`].
//!
//! Nothing here reads a clock: wasm32 has no `Instant`. Callers that want phase timings pass
//! `TransferOptions::clock` (seconds, any origin) and get them in [`TransferResult::timings`];
//! the progress callback also reports every phase change.

mod alignment;
pub mod collisions;
pub mod fit;
pub mod hem;
mod layers;
mod option_schema;
mod prepare;
pub mod problem;
pub mod proportional_scaling;
pub mod reference_points;
pub mod relative_location;
mod rest_pose;
pub mod sheets;
pub mod shape;

use std::ops::ControlFlow;

use glam::{DVec3, Vec3};

pub use crate::linalg::SolverKind;
pub use alignment::{rigid_alignment, RigidMap};
pub use collisions::{CollisionMethod, CollisionOptions};
pub use fit::TightThreshold;
pub use hem::HemOptions;
pub use problem::EnergyTerms;
pub use proportional_scaling::ScalingOptions;
pub use reference_points::{ReferenceBlend, ReferenceOptions, VertexReferences};

use crate::character::{Character, Garment};
use crate::skeleton::{BoneMatching, BoneOptions, RestPoseChange};

/// Internal length unit per metre: centimetres.
pub const INTERNAL_PER_METRE: f64 = 100.0;

/// Which source ↔ target correspondence to use (`correspondence`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CorrespondenceKind {
    /// Identity when the bodies share their topology, skeleton-driven otherwise.
    #[default]
    Auto,
    /// Identity by barycentric coordinates; different topologies are an error.
    SameTopology,
    /// A skeleton-driven registration of the bodies (works for any topology).
    SkeletonDriven,
}

/// Every tunable of the method.
#[derive(Clone, Debug)]
pub struct TransferOptions {
    pub correspondence: CorrespondenceKind,
    pub bones: BoneOptions,
    pub references: ReferenceOptions,
    pub scaling: ScalingOptions,
    /// α for loose interior vertices (Eq. 2), cm units.
    pub alpha_loose: f64,
    /// α on boundaries, seams and tight regions.
    pub alpha_strong: f64,
    /// β of the fit term (Eq. 3).
    pub beta: f64,
    pub tight_threshold: TightThreshold,
    /// A tight triangle's outward source normal must satisfy ⟨n, up⟩ > `tight_min_up`
    /// (docs/decisions/0005-tight-set-threshold-auto-and-tight-min-up-0.md).
    pub tight_min_up: f64,
    /// Connected pieces of the tight set smaller than this (cm², source area) are loose
    /// (`fit::drop_small_tight_islands`, beyond the paper); 0 keeps every piece.
    pub tight_min_island_cm2: f64,
    /// Radius (cm) over which the tight vertices' §4.2 targets are smoothed before §5
    /// (`fit::smooth_tight_targets`, beyond the paper); 0 = off.
    pub tight_target_smoothing_cm: f64,
    /// Radius over which the seam and boundary curves' targets are smoothed along the curves
    /// (cm; 0: off; `fit::smooth_feature_curves`).
    pub feature_curve_smoothing_cm: f64,
    /// Loose vertices' §4.2 targets are smoothed over this many times their distance to the
    /// source body (`fit::smooth_loose_targets`, beyond the paper); 0 = off.
    pub loose_target_smoothing: f64,
    /// The largest radius of that smoothing, cm.
    pub loose_target_smoothing_max_cm: f64,
    /// Weight each triangle's shape term by its source area over the mean (beyond the
    /// paper's unweighted sum; see `shape`); `false` = the printed sum.
    pub shape_area_weights: bool,
    /// Beyond the paper: the shape term's 2D-only targets T_t may not compress the fabric
    /// below this fraction of the proportional scaling's overall scale (`shape`'s module
    /// header); 0 = the paper (any in-plane map).
    pub shape_min_stretch: f64,
    /// World up (glTF: +Y).
    pub up: Vec3,
    pub solver: SolverKind,
    /// Cholesky only: the largest number of dofs a low-rank (Woodbury) update of the
    /// factorisation absorbs before it refactorises (see [`crate::linalg`]); `None` =
    /// automatic ([`crate::linalg::automatic_update_dofs`]: 4·10⁶ / dofs, at most 240),
    /// `Some(0)` = refactorise on every change.
    pub low_rank_max_dofs: Option<usize>,
    /// Iteration cap per optimisation (before collisions and after each collision step).
    pub max_iterations: usize,
    /// Stop when the relative energy decrease of one iteration is below this
    /// (docs/decisions/0012-relative-tolerance-1e-3-and-max-iterations-100.md).
    pub relative_tolerance: f64,
    pub collisions: CollisionOptions,
    /// Radius (cm) over which the one-frame vertices' bone points and directions are
    /// averaged with their neighbours' before §5 (`relative_location::smooth_frames`); 0 = off.
    pub frame_smoothing_cm: f64,
    /// Level-hem remedy (beyond the paper, off by default; see `hem`).
    pub hem: HemOptions,
    /// Run §5 at all; `false` returns the proportional scaling of §4 (a baseline).
    pub optimise: bool,
    /// ε of the regulariser ε Σ ‖p̃ − p̂‖² (cm⁻²).
    pub regularisation: f64,
    /// Garment vertices closer than this (metres) are welded.
    pub weld_tolerance: f32,
    /// Factor out a global rigid placement difference of the target (see `alignment`).
    pub rigid_alignment: bool,
    pub rigid_snap_degrees: f64,
    /// Optional clock in seconds for [`TransferResult::timings`].
    pub clock: Option<fn() -> f64>,
}

impl TransferOptions {
    /// The paper's procedure where the defaults go beyond it in ways that change results:
    /// proportional-scaling targets as they are, no level-hem term, and collisions resolved
    /// two at a time by pinning, each step to convergence (the `paper` preset of a job).
    pub fn paper() -> TransferOptions {
        TransferOptions { loose_target_smoothing: 0.0, collisions: CollisionOptions::paper(), hem: HemOptions::default(), feature_curve_smoothing_cm: 0.0, ..TransferOptions::default() }
    }
}

impl Default for TransferOptions {
    fn default() -> Self {
        Self {
            correspondence: CorrespondenceKind::Auto,
            bones: BoneOptions::default(),
            references: ReferenceOptions::default(),
            scaling: ScalingOptions::default(),
            alpha_loose: 0.5,
            alpha_strong: 1000.0,
            beta: 1000.0,
            tight_threshold: TightThreshold::default(),
            tight_min_up: 0.0,
            shape_area_weights: true,
            tight_target_smoothing_cm: 1.0,
            feature_curve_smoothing_cm: 4.0,
            loose_target_smoothing: 4.0,
            loose_target_smoothing_max_cm: 25.0,
            tight_min_island_cm2: 2.0,
            shape_min_stretch: 0.5,
            up: Vec3::Y,
            solver: SolverKind::Cholesky,
            low_rank_max_dofs: None,
            max_iterations: 100,
            relative_tolerance: 1e-3,
            collisions: CollisionOptions::default(),
            optimise: true,
            hem: HemOptions { enabled: true, ..HemOptions::default() },
            frame_smoothing_cm: 4.0,
            regularisation: 1e-6,
            weld_tolerance: 1e-5,
            rigid_alignment: true,
            rigid_snap_degrees: 5.0,
            clock: None,
        }
    }
}

/// Pipeline phases, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Prepare,
    ReferencePoints,
    ProportionalScaling,
    Optimisation,
    Collisions,
    Done,
}

impl Phase {
    pub fn name(&self) -> &'static str {
        match self {
            Phase::Prepare => "prepare",
            Phase::ReferencePoints => "reference_points",
            Phase::ProportionalScaling => "proportional_scaling",
            Phase::Optimisation => "optimisation",
            Phase::Collisions => "collisions",
            Phase::Done => "done",
        }
    }
}

/// What the progress callback sees.
#[derive(Clone, Copy, Debug)]
pub struct Progress<'a> {
    pub phase: Phase,
    /// Layer index (0 = innermost) and count.
    pub layer: usize,
    pub layer_count: usize,
    /// Iteration within the current optimisation; collision step within collisions.
    pub iteration: usize,
    /// Local/global iterations of this layer so far, over all its optimisations (monotone).
    pub total_iterations: usize,
    pub collision_step: usize,
    /// Current welded garment positions of this layer, metres.
    pub positions: &'a [Vec3],
    /// Original (`Garment::mesh`) vertex → index into `positions`, to show the garment as
    /// authored: `positions[welded_from[i]]` is vertex i.
    pub welded_from: &'a [u32],
    pub energy: EnergyTerms,
    /// Colliding vertices at the last detection.
    pub collisions_left: usize,
    /// Collision steps still to come, estimated from the rate so far (`None` before there is
    /// one, or outside the collision phase).
    pub collision_steps_left: Option<usize>,
}

/// Typed failures; `code()` is stable for the bindings.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum TransferError {
    #[error("the {which} character has no body mesh")]
    NoBody { which: &'static str },
    #[error("the source and target bodies differ in topology ({source_vertices}/{source_triangles} vs {target_vertices}/{target_triangles} vertices/triangles)")]
    TopologyMismatch { source_vertices: usize, source_triangles: usize, target_vertices: usize, target_triangles: usize },
    #[error(transparent)]
    SkeletonMismatch(#[from] crate::skeleton::HumanoidError),
    #[error("the source skeleton has no usable bones")]
    NoBones,
    #[error("garment {garment:?} is not manifold: {edges} edges have more than two triangles")]
    NonManifold { garment: String, edges: usize },
    #[error("bad input: {0}")]
    BadInput(String),
    #[error("the linear system of layer {layer} is not positive definite")]
    Solver { layer: usize },
    #[error("cancelled")]
    Cancelled,
}

impl TransferError {
    pub fn code(&self) -> &'static str {
        match self {
            TransferError::NoBody { .. } => "no_body",
            TransferError::TopologyMismatch { .. } => "topology_mismatch",
            TransferError::SkeletonMismatch(_) => "skeleton_mismatch",
            TransferError::NoBones => "no_bones",
            TransferError::NonManifold { .. } => "non_manifold",
            TransferError::BadInput(_) => "bad_input",
            TransferError::Solver { .. } => "solver",
            TransferError::Cancelled => "cancelled",
        }
    }
}

/// Per-phase durations in seconds (only with `TransferOptions::clock`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings {
    pub prepare: f64,
    pub reference_points: f64,
    pub proportional_scaling: f64,
    pub optimisation: f64,
    pub collisions: f64,
    pub total: f64,
}

/// One energy record: (collision step, iteration, energy). Within one collision step the
/// constraint set is fixed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyRecord {
    pub collision_step: usize,
    pub iteration: usize,
    pub energy: EnergyTerms,
}

/// The result for one layer.
#[derive(Clone, Debug)]
pub struct LayerResult {
    pub name: String,
    /// Result positions for the garment's own vertices (`Garment::mesh` order), metres.
    pub positions: Vec<Vec3>,
    /// The welded garment: positions of the result and of the proportional scaling (p̂ of
    /// §4.2, before collision updates), metres, and its triangles.
    pub welded_positions: Vec<Vec3>,
    pub welded_scaled: Vec<Vec3>,
    pub welded_source: Vec<Vec3>,
    pub welded_triangles: Vec<[u32; 3]>,
    /// Original vertex → welded vertex.
    pub welded_from: Vec<u32>,
    /// Initial tight set F (§5.2) and the final one (with collision-added triangles).
    pub tight_initial: Vec<bool>,
    pub tight_final: Vec<bool>,
    /// Welded vertices the contact method of the collision handling ever held.
    pub contact_vertices: Vec<bool>,
    /// The tight distance threshold used, metres.
    pub tight_threshold: f32,
    /// Boundary or seam vertices (welded).
    pub feature_vertices: Vec<bool>,
    /// Primary reference of each welded vertex: source bone index and parameter.
    pub primary_bone: Vec<(usize, f64)>,
    /// Outward orientation of each triangle: true when the winding normal points away from
    /// the body (else the winding is flipped relative to outward).
    pub outward_winding: Vec<bool>,
    pub iterations: usize,
    pub collision_steps: usize,
    pub collisions_resolved: usize,
    pub collisions_left: usize,
    /// Vertices the collision handling's last resort moved straight out of the body (the
    /// contact loop stopped with collisions left) and the longest such move, metres.
    pub collisions_projected: usize,
    pub collisions_projected_max: f32,
    pub factorisations: usize,
    /// Matrix changes absorbed by a low-rank update of the factorisation (Cholesky).
    pub low_rank_updates: usize,
    /// Set when posing the result back into the target's own pose brought the body into it and
    /// the layer was settled on the target (`rest_pose`): the vertices that moved by more than
    /// 0.1 mm and the longest move, metres.
    pub settled_after_posing: Option<(usize, f32)>,
    pub energy_history: Vec<EnergyRecord>,
    pub timings: Timings,
}

/// All layers, inner to outer.
#[derive(Clone, Debug)]
pub struct TransferResult {
    pub layers: Vec<LayerResult>,
    /// How the source's bones found the target's (same rig by name, or the humanoid map).
    pub bone_matching: BoneMatching,
    /// Set when the target was re-posed to the source's rest pose for the transfer (see
    /// `rest_pose`); the results are back in the target's own pose.
    pub rest_pose: Option<RestPoseChange>,
    /// Rigid placement factored out (identity in the usual case).
    pub rigid: RigidMap,
    /// Bodies of different topology: each source body vertex's place on the target body (the
    /// skeleton-driven registration the transfer corresponds through), metres, in the target's
    /// own frame and pose; `None` when the bodies correspond by identity.
    pub registered_body: Option<Vec<Vec3>>,
    pub timings: Timings,
}

/// Transfers `layers` (inner to outer) from `source` to `target`. Bodies of the same
/// topology correspond by identity, others through the skeleton-driven registration; bones
/// match by name or through the canonical humanoid; a target in another rest pose is
/// re-posed for the transfer and the results posed back. `progress` is called at every
/// phase change and every iteration; returning `ControlFlow::Break(())` cancels.
pub fn transfer(
    source: &Character,
    target: &Character,
    layers: &[Garment],
    options: &TransferOptions,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<TransferResult, TransferError> {
    rest_pose::transfer_in_source_pose(source, target, layers, options, progress)
}

pub(crate) fn to_metres(p: DVec3) -> Vec3 {
    (p / INTERNAL_PER_METRE).as_vec3()
}

#[cfg(test)]
mod tests;
