//! Cutting a tube into sewing panels: each panel is a grid of rows × columns of the tube,
//! with its own vertices (split at the seams, as glTF stores a garment with patterns), so
//! seams are where vertices of two panels coincide in 3D. Triangles are counter-clockwise
//! seen from outside (normals away from the body); the quad diagonals are mirrored between
//! her left and right halves so the triangulation itself is mirror symmetric.

use glam::DVec3;

use crate::tube::Tube;

/// A panel of a tube: columns `first_column..=last_column` (may pass N: wraps around) and
/// rows `first_row..=last_row`.
#[derive(Clone, Debug)]
pub struct PanelCut {
    pub name: String,
    pub first_column: usize,
    pub last_column: usize,
    pub first_row: usize,
    pub last_row: usize,
}

/// A garment layer split into panels.
#[derive(Clone, Debug, Default)]
pub struct SplitMesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Grid key (row, column mod N) of every vertex: equal keys weld.
    pub keys: Vec<(usize, usize)>,
    /// Per panel: name, vertex range, triangle range.
    pub panels: Vec<(String, std::ops::Range<usize>, std::ops::Range<usize>)>,
}

/// Smallest corner angle of a triangle, radians (a collapsed triangle counts as 0).
fn min_angle(p: [DVec3; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            if u.length_squared() == 0.0 || v.length_squared() == 0.0 { 0.0 } else { u.angle_between(v) }
        })
        .fold(f64::INFINITY, f64::min)
}

/// A panel given directly as a grid of points (rows × columns) with weld keys; `flip`
/// reverses the winding (for grids whose natural order faces the body).
#[derive(Clone, Debug)]
pub struct GridPanel {
    pub name: String,
    pub points: Vec<Vec<DVec3>>,
    pub keys: Vec<Vec<(usize, usize)>>,
    pub flip: bool,
}

impl SplitMesh {
    /// One panel made of several grids: vertices with equal keys are one vertex of the
    /// panel (grids joined inside a panel, not seamed).
    pub fn push_joined(&mut self, name: &str, grids: &[GridPanel]) {
        let first_vertex = self.positions.len();
        let first_triangle = self.triangles.len();
        let mut local: std::collections::BTreeMap<(usize, usize), u32> = std::collections::BTreeMap::new();
        for grid in grids {
            let mut id = Vec::new();
            for (row, keys) in grid.points.iter().zip(&grid.keys) {
                let mut ids = Vec::new();
                for (&p, &k) in row.iter().zip(keys) {
                    let v = *local.entry(k).or_insert_with(|| {
                        self.positions.push(p);
                        self.keys.push(k);
                        (self.positions.len() - 1) as u32
                    });
                    ids.push(v);
                }
                id.push(ids);
            }
            for r in 0..id.len().saturating_sub(1) {
                for c in 0..id[r].len().saturating_sub(1) {
                    let (a, b, cc, d) = (id[r][c], id[r][c + 1], id[r + 1][c + 1], id[r + 1][c]);
                    // The diagonal that gives the larger smallest angle (lofted grids shear).
                    let pos = |v: u32| self.positions[v as usize];
                    let worst = |ts: &[[u32; 3]; 2]| ts.iter().map(|t| min_angle(t.map(pos))).fold(f64::INFINITY, f64::min);
                    let (bd, ac) = ([[a, d, b], [b, d, cc]], [[a, d, cc], [a, cc, b]]);
                    let pair = if worst(&ac) > worst(&bd) + 1e-9 { ac } else { bd };
                    for t in pair {
                        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                            continue;
                        }
                        self.triangles.push(if grid.flip { [t[0], t[2], t[1]] } else { t });
                    }
                }
            }
        }
        self.panels.push((name.to_owned(), first_vertex..self.positions.len(), first_triangle..self.triangles.len()));
    }

    /// One panel from one grid (its keys are distinct within the panel).
    pub fn push_grid(&mut self, panel: &GridPanel) {
        self.push_joined(&panel.name, std::slice::from_ref(panel));
    }
}

pub fn cut(tube: &Tube, cuts: &[PanelCut]) -> SplitMesh {
    let mut mesh = SplitMesh::default();
    let n = tube.columns;
    for cut in cuts {
        let first_vertex = mesh.positions.len();
        let first_triangle = mesh.triangles.len();
        let width = cut.last_column - cut.first_column + 1;
        for row in cut.first_row..=cut.last_row {
            for column in cut.first_column..=cut.last_column {
                mesh.positions.push(tube.position(row, column));
                mesh.keys.push((row, column % n));
            }
        }
        let id = |row: usize, column: usize| (first_vertex + (row - cut.first_row) * width + (column - cut.first_column)) as u32;
        for row in cut.first_row..cut.last_row {
            for column in cut.first_column..cut.last_column {
                let (a, b, c, d) = (id(row, column), id(row, column + 1), id(row + 1, column + 1), id(row + 1, column));
                // Her left half (0 < θ < π) uses diagonal a–c, her right half b–d.
                if column % n < n / 2 {
                    mesh.triangles.push([a, c, b]);
                    mesh.triangles.push([a, d, c]);
                } else {
                    mesh.triangles.push([a, d, b]);
                    mesh.triangles.push([b, d, c]);
                }
            }
        }
        mesh.panels.push((cut.name.clone(), first_vertex..mesh.positions.len(), first_triangle..mesh.triangles.len()));
    }
    mesh
}
