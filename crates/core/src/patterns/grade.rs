//! Graded patterns of a transferred garment (paper §5.5): cut along the source seams,
//! flatten every panel (LSCM or the source pattern as the start, then ARAP; then, where the
//! panel's L² stretch is above `stretch_limit`, the least-stretch refinement, holding every
//! boundary edge and, if that is not enough, runs of the boundary), align it rigidly to its
//! source panel and measure stretch, size change and seam agreement. Panels are graded
//! relative to the source pattern by default
//! (docs/decisions/0017-patterns-graded-relative-to-the-source.md).

use std::collections::BTreeMap;

use glam::{DMat2, DVec2, DVec3, Vec2, Vec3};

use super::arap::{nearest_rotation, refine_arap, refine_arap_to_shapes, ArapOptions, Bend};
use super::charts::{panels, pattern_vertices};
use super::curvature::max_angle_defect;
use super::least_stretch::{refine_least_stretch, LeastStretchOptions};
use super::lscm::flatten_lscm;
use super::seams::{seam_lengths, Seam};
use super::stretch::{l2_stretch, Stretch};
use super::align::align_rigid;
use super::PatternError;

/// Where the flattening of each panel starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatternStart {
    /// Least squares conformal map of the graded panel (needs no source pattern).
    Lscm,
    /// The source panel itself (a good start: the graded panel is a deformation of it).
    Source,
    /// Both, keeping the refinement with the lower energy (twice the work; robust when the
    /// graded panel is far from the source or the source pattern far from an isometry).
    Best,
}

/// What shape each graded triangle tends to in the flattening.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PatternRest {
    /// The source pattern's triangle, stretched by the garment's in-plane strain from the
    /// source 3D garment to the graded one (needs the source patterns and 3D positions;
    /// otherwise `Garment`). The identity transfer gives back the source patterns exactly,
    /// and wherever the source pattern differs from an isometry of its 3D garment (ease,
    /// the pattern maker's own flattening) the graded one differs the same way.
    Source,
    /// An isometry of the graded 3D garment (the paper's flattening of the result).
    Garment,
}

/// Options of the pattern grading (§5.5).
#[derive(Clone, Copy, Debug)]
pub struct GradeOptions {
    pub start: PatternStart,
    pub rest: PatternRest,
    pub arap: ArapOptions,
    /// A panel whose ARAP pattern has a normalised L² stretch above this, or a folded
    /// (flipped) triangle, is refined for the least stretch ([`refine_least_stretch`],
    /// boundary edges held at the same lengths, area kept) and the refinement kept when it
    /// folds less or stretches less. The default is the paper's 1.003: below it
    /// the pattern keeps the source pattern's own shape (its ease: the identity transfer
    /// gives the source patterns back), above it stretch wins. `f64::INFINITY` turns the
    /// refinement off, `1.0` runs it on every panel
    /// (docs/decisions/0018-least-stretch-refinement-above-l2-1-003.md).
    pub stretch_limit: f64,
    pub least_stretch: LeastStretchOptions,
    /// Where holding every boundary edge at its length leaves a panel above `stretch_limit`,
    /// the least-stretch refinement is repeated holding boundary runs of at most a quarter,
    /// a half and all of this length instead (metres; [`super::seams::boundary_runs`]),
    /// stopping at the first under the limit. The two sides of a seam then still have the
    /// same length at every run's end, while the stretch spreads along the rim: between the
    /// ends they may differ by a few mm ([`super::seams::Seam::drift`]; notches go where they
    /// meet). 0 holds every edge only
    /// (docs/decisions/0019-held-boundary-runs-200-mm-seam-drift-and-notches.md).
    pub held_run_length: f64,
    /// Hold every boundary edge at its graded 3D length instead of at its source pattern's
    /// ratio to the source 3D length: for source coordinates that are no drafted pattern (the
    /// islands of a texture atlas), whose two sides of a seam differ in length.
    pub seams_at_3d_length: bool,
}

impl Default for GradeOptions {
    fn default() -> Self {
        Self {
            start: PatternStart::Best,
            rest: PatternRest::Source,
            arap: ArapOptions::default(),
            stretch_limit: 1.003,
            least_stretch: LeastStretchOptions::default(),
            held_run_length: 0.2,
            seams_at_3d_length: false,
        }
    }
}

/// The rest shape of every triangle for [`PatternRest::Source`]: with S, G and U the
/// source 3D, graded 3D and source pattern triangles as 2×2 edge matrices (S and G in their
/// own planes), F = G S⁻¹ is the in-plane deformation and R its nearest rotation, A = S U⁻¹
/// maps the pattern onto the source garment, and the rest triangle is V = (R A)⁻¹ G: the
/// source pattern triangle under the strain R⁻¹F = P, seen from the pattern (V = A⁻¹ P S).
/// A degenerate source triangle or pattern falls back to G itself, a degenerate G to U.
fn source_relative_shapes(graded: &[DVec3], source: &[DVec3], source_uv: &[DVec2], triangles: &[[u32; 3]]) -> Vec<[DVec2; 3]> {
    let edges = |q: [DVec2; 3]| DMat2::from_cols(q[1] - q[0], q[2] - q[0]);
    let plane = |p: &[DVec3], t: &[u32; 3]| super::triangle_frame::TriangleFrame::new(t.map(|v| p[v as usize])).map(|f| f.local);
    triangles
        .iter()
        .map(|t| {
            let u = t.map(|v| source_uv[v as usize]);
            let Some(g) = plane(graded, t) else { return u };
            let Some(s) = plane(source, t) else { return g };
            let (ge, se, ue) = (edges(g), edges(s), edges(u));
            if se.determinant().abs() < 1e-24 || ue.determinant().abs() < 1e-24 {
                return g;
            }
            let rotation = nearest_rotation(ge * se.inverse());
            let to_pattern = (rotation * se * ue.inverse()).inverse();
            let v = to_pattern * ge;
            [DVec2::ZERO, v.x_axis, v.y_axis]
        })
        .collect()
}

/// The bends of a panel's outline for [`refine_arap_to_shapes`]: at every boundary vertex b
/// that is no corner of the source outline ([`super::fairness::is_corner`]), with its neighbours a and c along the loop, the source
/// pattern's edges a→b and b→c under the strain of the triangle on edge (a, b), in that
/// triangle's rest frame (`rest`, from [`source_relative_shapes`]), each at its held length
/// (`held`, where held): the second difference that turns as the source does between edges
/// as long as the flattening holds them. Inside a straight run of the source outline a bend
/// weighs `straight_factor` times more.
fn outline_bends(triangles: &[[u32; 3]], source_uv: &[DVec2], rest: &[[DVec2; 3]], held: &BTreeMap<(u32, u32), f64>, straight_factor: f64) -> Vec<Bend> {
    let positions = source_uv.iter().map(|p| p.as_vec2().extend(0.0)).collect();
    let topology = crate::mesh::topology(&crate::mesh::TriMesh::new(positions, triangles.to_vec()));
    let edges = |q: [DVec2; 3]| DMat2::from_cols(q[1] - q[0], q[2] - q[0]);
    let at_length = |e: DVec2, (p, q): (u32, u32)| held.get(&(p.min(q), p.max(q))).map_or(e, |&l| e.normalize_or_zero() * l);
    // The vertices inside the source outline's straight runs (between corners, within
    // `fairness::STRAIGHT` of their chord), whose bends weigh `straight_factor` times more.
    let uv32: Vec<glam::Vec2> = source_uv.iter().map(|p| p.as_vec2()).collect();
    let mut on_straight_run = vec![false; source_uv.len()];
    for run in super::fairness::outline_runs(triangles, &uv32, &uv32).iter().filter(|r| r.source_straightness <= super::fairness::STRAIGHT) {
        for &v in &run.vertices[1..run.vertices.len() - 1] {
            on_straight_run[v as usize] = true;
        }
    }
    let mut bends = Vec::new();
    for l in topology.boundary_loops.iter().filter(|l| l.len() >= 3) {
        let n = l.len();
        for k in 0..n {
            let (a, b, c) = (l[(k + n - 1) % n], l[k], l[(k + 1) % n]);
            let (sa, sb, sc) = (source_uv[a as usize], source_uv[b as usize], source_uv[c as usize]);
            if sa == sb || sb == sc || super::fairness::is_corner(sa, sb, sc) {
                continue;
            }
            // The triangle on the boundary edge (a, b).
            let Some(&t) = topology.vertex_triangles[a as usize].iter().find(|&&t| triangles[t as usize].contains(&b)) else { continue };
            let source = edges(triangles[t as usize].map(|v| source_uv[v as usize]));
            if source.determinant().abs() < 1e-24 {
                continue;
            }
            let strain = edges(rest[t as usize]) * source.inverse();
            let (ab, bc) = (strain * (sb - sa), strain * (sc - sb));
            let weight = if on_straight_run[b as usize] { straight_factor } else { 1.0 };
            bends.push(Bend { vertices: [a, b, c], triangle: t, target: at_length(bc, (b, c)) - at_length(ab, (a, b)), weight });
        }
    }
    bends
}

/// One graded panel.
#[derive(Clone, Debug)]
pub struct GradedPanel {
    /// Split vertices of the garment in this panel.
    pub vertices: Vec<u32>,
    /// Triangles local to `vertices`.
    pub triangles: Vec<[u32; 3]>,
    /// The graded pattern, metres, aligned onto the source panel.
    pub uv: Vec<Vec2>,
    pub stretch: Stretch,
    /// Pattern area and perimeter, m² and m; and the source panel's.
    pub area: f64,
    pub perimeter: f64,
    pub source_area: Option<f64>,
    pub source_perimeter: Option<f64>,
    pub arap_iterations: usize,
    /// Iterations of the least-stretch refinements when one ran and was kept (all of them up
    /// to the kept one).
    pub least_stretch_iterations: Option<usize>,
    /// The longest boundary run the kept refinement held, metres (0: every edge).
    pub held_run: Option<f64>,
    /// Whether the panel was graded relative to its source pattern ([`PatternRest::Source`]
    /// and the source is a true-scale pattern of its panel), else flattened from the 3D alone.
    pub relative_to_source: bool,
    /// The largest angle defect of the 3D panel, radians, and its split vertex
    /// ([`max_angle_defect`]): curvature the flattening cannot remove.
    pub angle_defect_max: Option<(f64, u32)>,
}

/// All graded panels and seams of a garment.
#[derive(Clone, Debug)]
pub struct GradedPatterns {
    pub panels: Vec<GradedPanel>,
    pub seams: Vec<Seam>,
    /// The graded pattern of every split vertex (the garment's new `TEXCOORD_0`).
    pub uv: Vec<Vec2>,
}

fn area_and_perimeter(uv: &[DVec2], triangles: &[[u32; 3]]) -> (f64, f64) {
    let area = triangles.iter().map(|t| 0.5 * (uv[t[1] as usize] - uv[t[0] as usize]).perp_dot(uv[t[2] as usize] - uv[t[0] as usize])).sum();
    let perimeter = super::seams::boundary_edges(triangles).iter().map(|e| uv[e[0] as usize].distance(uv[e[1] as usize])).sum();
    (area, perimeter)
}

/// Grades the patterns of a garment given split at its seams: `positions` (3D, graded),
/// `triangles`, `weld` (split → welded vertex) and the source patterns `source_uv`.
pub fn grade_patterns(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    weld: &[u32],
    source_uv: Option<&[Vec2]>,
    options: &GradeOptions,
) -> Result<GradedPatterns, PatternError> {
    grade_patterns_from_source(positions, triangles, weld, source_uv, None, options)
}

/// Twice the signed area of a panel's pattern (`uv` indexed by garment vertex, the panel's
/// triangles by its local vertices).
fn uv_signed_area(uv: &[Vec2], vertices: &[u32], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| uv[vertices[v as usize] as usize].as_dvec2());
            (b - a).perp_dot(c - a)
        })
        .sum()
}

/// [`grade_patterns`] with the source garment's 3D positions (split, like `positions`),
/// which [`PatternRest::Source`] needs.
pub fn grade_patterns_from_source(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    weld: &[u32],
    source_uv: Option<&[Vec2]>,
    source_positions: Option<&[Vec3]>,
    options: &GradeOptions,
) -> Result<GradedPatterns, PatternError> {
    if weld.len() != positions.len()
        || source_uv.is_some_and(|uv| uv.len() != positions.len())
        || source_positions.is_some_and(|p| p.len() != positions.len())
    {
        return Err(PatternError::BadInput("weld map or source patterns do not match the vertex count".into()));
    }
    if let Some(&bad) = triangles.iter().flatten().find(|&&v| v as usize >= positions.len()) {
        return Err(PatternError::BadInput(format!("triangle index {bad} past the vertex count")));
    }
    // Triangles on one vertex per pattern point (`pattern_vertices`); the duplicates take
    // their vertex's graded pattern at the end.
    let canonical = source_uv.map(|uv| pattern_vertices(weld, uv));
    let merged: Vec<[u32; 3]>;
    let triangles = match &canonical {
        Some(c) => {
            merged = triangles.iter().map(|t| t.map(|v| c[v as usize])).collect();
            merged.as_slice()
        }
        None => triangles,
    };
    let mut uv_all = vec![Vec2::ZERO; positions.len()];
    let mut panel_of_vertex = vec![u32::MAX; positions.len()];
    let mut graded = Vec::new();
    let mut all_panels = panels(positions.len(), triangles);
    // A panel whose source pattern runs against its triangles' winding (a garment wound
    // inward, its normals towards the body, as some exporters write it) is flattened with its
    // triangles turned over: its graded pattern is then the source pattern graded, not its
    // mirror image, and the source pattern counts as one (no flipped triangle).
    if let Some(uv) = source_uv {
        for panel in &mut all_panels {
            if uv_signed_area(uv, &panel.vertices, &panel.triangles) < 0.0 {
                panel.triangles.iter_mut().for_each(|t| t.swap(1, 2));
            }
        }
    }
    // Every panel's boundary edges, and the panels on each welded boundary edge (once per side).
    let mut boundaries: Vec<Vec<[u32; 2]>> = all_panels.iter().map(|panel| super::seams::boundary_edges(&panel.triangles)).collect();
    let mut sides: BTreeMap<(u32, u32), Vec<u32>> = BTreeMap::new();
    for (index, (panel, edges)) in all_panels.iter().zip(&boundaries).enumerate() {
        for e in edges {
            let (a, b) = (weld[panel.vertices[e[0] as usize] as usize], weld[panel.vertices[e[1] as usize] as usize]);
            sides.entry((a.min(b), a.max(b))).or_default().push(index as u32);
        }
    }
    for (index, panel) in all_panels.into_iter().enumerate() {
        let p3: Vec<DVec3> = panel.vertices.iter().map(|&v| positions[v as usize].as_dvec3()).collect();
        let source: Option<Vec<DVec2>> = source_uv.map(|uv| panel.vertices.iter().map(|&v| uv[v as usize].as_dvec2()).collect());
        // Every boundary edge keeps its 3D length: seams then match across panels, and hems
        // keep their length.
        let held = std::mem::take(&mut boundaries[index]);
        // Relative to the source: each triangle's rest shape is its source pattern triangle
        // under the garment's strain, and each boundary edge keeps the ratio of its source
        // pattern length to its source 3D length (close to 1 on sewable source patterns, so
        // the two sides of a seam still get the same length).
        // Only where the source texture coordinates are a sewing pattern of the source panel
        // (true scale within 10 %, normalised L2 ≤ 1.05, none flipped): a texture atlas in
        // [0, 1] from another tool would otherwise set the scale of the graded pattern.
        let source_is_pattern = |uv: &[DVec2], s3: &[DVec3]| {
            let s = l2_stretch(uv, s3, &panel.triangles);
            (s.area_ratio - 1.0).abs() <= 0.1 && s.l2_normalised <= 1.05 && s.flipped == 0
        };
        let source_3d: Option<Vec<DVec3>> = source_positions.map(|s3| panel.vertices.iter().map(|&v| s3[v as usize].as_dvec3()).collect());
        let relative = match (options.rest, &source, &source_3d) {
            (PatternRest::Source, Some(uv), Some(s3)) if source_is_pattern(uv, s3) => Some((uv, s3)),
            _ => None,
        };
        let rest: Option<Vec<[DVec2; 3]>> = relative.map(|(uv, s3)| source_relative_shapes(&p3, s3, uv, &panel.triangles));
        // The held boundary edges' lengths: the 3D length, times the source pattern's ratio.
        let held_lengths: Vec<([u32; 2], f64)> = held
            .iter()
            .map(|&[i, j]| {
                let (i, j) = (i as usize, j as usize);
                let ratio = match relative {
                    Some((uv, s3)) if !options.seams_at_3d_length => uv[i].distance(uv[j]) / s3[i].distance(s3[j]).max(1e-12),
                    _ => 1.0,
                };
                ([i as u32, j as u32], p3[i].distance(p3[j]) * ratio)
            })
            .collect();
        let welded = |v: u32| weld[panel.vertices[v as usize] as usize];
        let partner = |e: [u32; 2]| {
            let (a, b) = (welded(e[0]), welded(e[1]));
            match sides.get(&(a.min(b), a.max(b))).map(Vec::as_slice) {
                Some([p, q]) => Some(if *p == index as u32 { *q } else { *p }),
                Some([_]) | None => None,
                Some(_) => Some(u32::MAX),
            }
        };
        let target: BTreeMap<[u32; 2], f64> = held_lengths.iter().copied().collect();
        let held_runs = |max_length: f64| -> Vec<(Vec<[u32; 2]>, f64)> {
            super::seams::boundary_runs(&held, welded, partner, |e| p3[e[0] as usize].distance(p3[e[1] as usize]), max_length)
                .into_iter()
                .map(|run| {
                    let total = run.iter().map(|e| target[e]).sum();
                    (run, total)
                })
                .collect()
        };
        let bends: Vec<Bend> = match (&rest, relative) {
            (Some(shapes), Some((uv, _))) if options.arap.bend_weight > 0.0 => {
                let lengths = held_lengths.iter().map(|&([i, j], l)| ((i.min(j), i.max(j)), l)).collect();
                outline_bends(&panel.triangles, uv, shapes, &lengths, options.arap.straight_bend_factor)
            }
            _ => Vec::new(),
        };
        let refine = |start: &[DVec2]| match &rest {
            Some(shapes) => refine_arap_to_shapes(shapes, &panel.triangles, start, &held_lengths, &bends, &options.arap, index),
            None => refine_arap(&p3, &panel.triangles, start, &held, &options.arap, index),
        };
        let refined = match (options.start, &source) {
            (PatternStart::Source, Some(s)) => refine(s)?,
            (PatternStart::Best, Some(s)) => {
                let from_source = refine(s)?;
                let from_lscm = refine(&flatten_lscm(&p3, &panel.triangles, index)?)?;
                if from_lscm.energy < from_source.energy { from_lscm } else { from_source }
            }
            _ => refine(&flatten_lscm(&p3, &panel.triangles, index)?)?,
        };
        let (mut uv, least_stretch_iterations, held_run) = refine_above_stretch_limit(&p3, &panel.triangles, refined.uv, &held_runs, options, index)?;
        let (mut source_area, mut source_perimeter) = (None, None);
        if let Some(source) = &source {
            let motion = align_rigid(&uv, source, None);
            uv.iter_mut().for_each(|p| *p = motion.apply(*p));
            let (a, p) = area_and_perimeter(source, &panel.triangles);
            source_area = Some(a);
            source_perimeter = Some(p);
        }
        let stretch = l2_stretch(&uv, &p3, &panel.triangles);
        let (area, perimeter) = area_and_perimeter(&uv, &panel.triangles);
        for (local, &v) in panel.vertices.iter().enumerate() {
            uv_all[v as usize] = uv[local].as_vec2();
            panel_of_vertex[v as usize] = index as u32;
        }
        graded.push(GradedPanel {
            angle_defect_max: max_angle_defect(&p3, &panel.triangles).map(|(d, local)| (d, panel.vertices[local as usize])),
            vertices: panel.vertices,
            triangles: panel.triangles,
            uv: uv.iter().map(|p| p.as_vec2()).collect(),
            stretch,
            area,
            perimeter,
            source_area,
            source_perimeter,
            arap_iterations: refined.iterations,
            least_stretch_iterations,
            held_run,
            relative_to_source: rest.is_some(),
        });
    }
    for (v, &c) in canonical.iter().flatten().enumerate() {
        if c as usize != v {
            uv_all[v] = uv_all[c as usize];
            panel_of_vertex[v] = panel_of_vertex[c as usize];
        }
    }
    let uv64: Vec<DVec2> = uv_all.iter().map(|p| p.as_dvec2()).collect();
    let seams = seam_lengths(triangles, &panel_of_vertex, weld, &uv64);
    Ok(GradedPatterns { panels: graded, seams, uv: uv_all })
}

/// Runs of held boundary edges for a run length: each run's edges and its target length.
type HeldRuns<'a> = dyn Fn(f64) -> Vec<(Vec<[u32; 2]>, f64)> + 'a;

/// The least-stretch refinement of a panel whose ARAP pattern `uv` is above
/// `options.stretch_limit` or folds: every boundary edge held first; where that stays above
/// the limit, runs of a quarter, a half and all of `held_run_length` (each refinement starting
/// from the last). A refinement is kept when it stretches less, or unfolds what ARAP left
/// folded (a flipped triangle is left out of the L² sum, so it is compared first). Returns
/// the pattern, and the iterations and held run length of the refinement kept.
fn refine_above_stretch_limit(
    p3: &[DVec3],
    triangles: &[[u32; 3]],
    mut uv: Vec<DVec2>,
    held_runs: &HeldRuns<'_>,
    options: &GradeOptions,
    index: usize,
) -> Result<(Vec<DVec2>, Option<usize>, Option<f64>), PatternError> {
    let (mut least_stretch_iterations, mut held_run) = (None, None);
    let arap_stretch = l2_stretch(&uv, p3, triangles);
    if !options.stretch_limit.is_finite() || (arap_stretch.l2_normalised <= options.stretch_limit && arap_stretch.flipped == 0) {
        return Ok((uv, None, None));
    }
    let mut best = (arap_stretch.flipped, arap_stretch.l2_normalised);
    let mut start = uv.clone();
    let ladder = [0.0, 0.25, 0.5, 1.0].map(|f| f * options.held_run_length);
    let mut ran = 0;
    for (step, &run_length) in ladder.iter().enumerate() {
        if step > 0 && !(run_length > ladder[step - 1]) {
            continue;
        }
        // Freer runs stop once under the limit (a margin of 0.0001 below it), so the two sides
        // of a seam drift apart between the runs' ends only as far as needed.
        let least_options = LeastStretchOptions { stop_at_stretch: if step > 0 { options.stretch_limit - 1e-4 } else { 0.0 }, ..options.least_stretch };
        let Some(least) = refine_least_stretch(p3, triangles, &start, &held_runs(run_length), &least_options, index)? else {
            break;
        };
        ran += least.iterations;
        let stretch = l2_stretch(&least.uv, p3, triangles);
        if (stretch.flipped, stretch.l2_normalised) < best {
            best = (stretch.flipped, stretch.l2_normalised);
            uv = least.uv.clone();
            least_stretch_iterations = Some(ran);
            held_run = Some(run_length);
        }
        if stretch.flipped == 0 && stretch.l2_normalised <= options.stretch_limit {
            break;
        }
        start = least.uv;
    }
    Ok((uv, least_stretch_iterations, held_run))
}
