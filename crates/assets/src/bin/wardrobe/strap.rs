//! A shoulder strap from a front edge of a tube to a back edge (overall bib to back
//! waistband): for each strap column, the vertical-ish plane through its front end P_f and
//! back end P_b (u = unit(P_f − P_b), up = Y made orthogonal to u), polar coordinates
//! around their midpoint; the radius is the convex hull of the body's cut by that plane
//! above the chord (arms and head left out) with P_f and P_b, plus an ease vanishing at
//! the ends, pushed out to the clearance. One panel per strap; her right strap is the
//! mirror image of her left one.

use glam::{DVec2, DVec3};

use crate::body::Body;
use crate::error::WardrobeError;
use crate::panels::GridPanel;
use crate::section::{convex_hull, radial};
use crate::tube::Tube;

const ROWS: usize = 48;
const STRAP_KEY: usize = 4_000_000;

/// Her left strap from front columns `columns` of `front_row` to the mirrored back
/// columns (N/2 − j) of `back_row`; `side` 1 mirrors it to her right.
pub fn strap(
    body: &Body,
    tube: &Tube,
    front_row: usize,
    back_row: usize,
    columns: std::ops::RangeInclusive<usize>,
    side: usize,
    top: f64,
) -> Result<GridPanel, WardrobeError> {
    let n = tube.columns;
    let columns: Vec<usize> = columns.collect();
    let mut grid: Vec<Vec<DVec3>> = vec![Vec::new(); ROWS + 1];
    for &j in &columns {
        let (front, back) = (tube.position(front_row, j), tube.position(back_row, n / 2 - j));
        let c = 0.5 * (front + back);
        let u = (front - back).normalize();
        let up = (DVec3::Y - u * DVec3::Y.dot(u)).normalize();
        let normal = u.cross(up);
        let half = front.distance(c);
        let mut points = Vec::new();
        for (t, tri) in body.bvh.triangles.iter().enumerate() {
            if body.arm_triangle[t] || body.head_triangle[t] {
                continue;
            }
            let p = tri.map(|v| body.bvh.positions[v as usize]);
            for (a, b) in [(p[0], p[1]), (p[1], p[2]), (p[2], p[0])] {
                let (da, db) = ((a - c).dot(normal), (b - c).dot(normal));
                if da * db < 0.0 {
                    let q = a + (b - a) * (da / (da - db));
                    let local = DVec2::new((q - c).dot(u), (q - c).dot(up));
                    if local.y > 0.0 && q.y < top {
                        points.push(local);
                    }
                }
            }
        }
        points.push(DVec2::new(half, 0.0));
        points.push(DVec2::new(-half, 0.0));
        let hull = convex_hull(points);
        for (i, row) in grid.iter_mut().enumerate() {
            let phi = std::f64::consts::PI * i as f64 / ROWS as f64;
            let at = |r: f64| c + (u * phi.cos() + up * phi.sin()) * r;
            if i == 0 || i == ROWS {
                row.push(if i == 0 { front } else { back });
                continue;
            }
            let mut r = radial(&hull, DVec2::ZERO, std::f64::consts::FRAC_PI_2 - phi).unwrap_or(half) + 0.006 * phi.sin().sqrt();
            for _ in 0..12 {
                let (d, inside) = body.clearance(at(r));
                let signed = if inside { -d } else { d };
                if signed >= 0.004 {
                    break;
                }
                r += 0.004 - signed + 0.0005;
            }
            row.push(at(r));
        }
    }
    let mirror = |p: DVec3| if side == 0 { p } else { DVec3::new(-p.x, p.y, p.z) };
    let front_column = |j: usize| if side == 0 { j % n } else { (n - j) % n };
    let back_column = |j: usize| if side == 0 { n / 2 - j } else { n / 2 + j };
    let points: Vec<Vec<DVec3>> = grid.iter().map(|row| row.iter().map(|&p| mirror(p)).collect()).collect();
    let keys: Vec<Vec<(usize, usize)>> = (0..=ROWS)
        .map(|i| {
            columns
                .iter()
                .enumerate()
                .map(|(k, &j)| match i {
                    0 => (front_row, front_column(j)),
                    i if i == ROWS => (back_row, back_column(j)),
                    i => (STRAP_KEY + side * 1000 + i, k),
                })
                .collect()
        })
        .collect();
    let (a, b, d) = (points[0][0], points[0][1], points[1][0]);
    let normal = (d - a).cross(b - a);
    let j0 = columns[0];
    let centre = mirror(0.5 * (tube.position(front_row, j0) + tube.position(back_row, n / 2 - j0)));
    let flip = normal.dot(a + d - 2.0 * centre) < 0.0;
    let label = if side == 0 { "left" } else { "right" };
    Ok(GridPanel { name: format!("{label}-strap"), points, keys, flip })
}
