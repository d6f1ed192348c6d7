//! Graded patterns of a transferred garment (paper §5.5): cut along the source seams,
//! flatten every panel (LSCM or the source pattern as the start, then ARAP), align it
//! rigidly to its source panel and measure stretch, size change and seam agreement.

use glam::{DVec2, DVec3, Vec2, Vec3};

use super::arap::{refine_arap, ArapOptions};
use super::charts::panels;
use super::curvature::max_angle_defect;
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

#[derive(Clone, Copy, Debug)]
pub struct GradeOptions {
    pub start: PatternStart,
    pub arap: ArapOptions,
}

impl Default for GradeOptions {
    fn default() -> Self {
        Self { start: PatternStart::Best, arap: ArapOptions::default() }
    }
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
    if weld.len() != positions.len() || source_uv.is_some_and(|uv| uv.len() != positions.len()) {
        return Err(PatternError::BadInput("weld map or source patterns do not match the vertex count".into()));
    }
    if let Some(&bad) = triangles.iter().flatten().find(|&&v| v as usize >= positions.len()) {
        return Err(PatternError::BadInput(format!("triangle index {bad} past the vertex count")));
    }
    let mut uv_all = vec![Vec2::ZERO; positions.len()];
    let mut panel_of_vertex = vec![u32::MAX; positions.len()];
    let mut graded = Vec::new();
    for (index, panel) in panels(positions.len(), triangles).into_iter().enumerate() {
        let p3: Vec<DVec3> = panel.vertices.iter().map(|&v| positions[v as usize].as_dvec3()).collect();
        let source: Option<Vec<DVec2>> = source_uv.map(|uv| panel.vertices.iter().map(|&v| uv[v as usize].as_dvec2()).collect());
        // Every boundary edge keeps its 3D length: seams then match across panels, and hems
        // keep their length.
        let held = super::seams::boundary_edges(&panel.triangles);
        let refine = |start: &[DVec2]| refine_arap(&p3, &panel.triangles, start, &held, &options.arap, index);
        let refined = match (options.start, &source) {
            (PatternStart::Source, Some(s)) => refine(s)?,
            (PatternStart::Best, Some(s)) => {
                let from_source = refine(s)?;
                let from_lscm = refine(&flatten_lscm(&p3, &panel.triangles, index)?)?;
                if from_lscm.energy < from_source.energy { from_lscm } else { from_source }
            }
            _ => refine(&flatten_lscm(&p3, &panel.triangles, index)?)?,
        };
        let mut uv = refined.uv;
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
        });
    }
    let uv64: Vec<DVec2> = uv_all.iter().map(|p| p.as_dvec2()).collect();
    let seams = seam_lengths(triangles, &panel_of_vertex, weld, &uv64);
    Ok(GradedPatterns { panels: graded, seams, uv: uv_all })
}
