//! A short set-in sleeve lofted from the armhole along the upper arm bone.
//!
//! Frame: a = unit(elbow − shoulder joint), e1 = Y made orthogonal to a, e2 = a × e1; a
//! point is (τ, ψ, r): τ along the bone, ψ around it (direction sin ψ e2 + cos ψ e1), r
//! from it. Row 0 is the armhole loop itself (the body's top edge and the yoke's outer
//! edge); rows below level out within a few rows to planes τ = const down to the hem
//! (60 % of the upper arm), with angles blending to even spacing and radii blending from
//! the armhole's to the arm's convex section (arm triangles only) plus ease, pushed out to
//! the clearance. The underarm sleeve seam is the loop's first/last column (the side seam's
//! top): one panel, cut there. Then the panel is kept off the skin (`keep_clear`: a long
//! quad of the cap over the front of the shoulder dipped 3.5 mm into it between clear
//! vertices) and relaxed towards a developable surface (`develop`), the armhole fixed.

use glam::{DVec2, DVec3};

use crate::body::Body;
use crate::error::WardrobeError;
use crate::panels::GridPanel;
use crate::section::{convex_hull, direction, radial};

const ROWS: usize = 24;
const CONVERGE_ROWS: usize = 11;
const SLEEVE_KEY: usize = 5_000_000;
const EASE: f64 = 0.012;
const HEM_FRACTION: f64 = 0.6;
const BLEND_ROWS: f64 = 4.5;
const ARMHOLE_EASE: f64 = 0.003;
const EASE_LENGTH: f64 = 0.04;
/// Distance every vertex keeps from the skin, and every quad centre and edge midpoint.
const CLEARANCE: f64 = 0.004;
const SAMPLE_CLEARANCE: f64 = 0.0025;
/// Towards a developable sleeve (`develop`): its first row is the armhole, sewn to the body.
const RELAXATION: crate::develop::Relaxation = crate::develop::Relaxation { rounds: 8, iterations: 4, anchor: 0.02, fixed_rows: 1 };

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// `armhole`: closed loop (first point repeated at the end) with weld keys; `side` 1 = her
/// right (the arm's points are then at x < 0).
pub fn sleeve(
    body: &Body,
    armhole: &[(DVec3, (usize, usize))],
    shoulder: DVec3,
    elbow: DVec3,
    side: usize,
    name: &str,
) -> Result<GridPanel, WardrobeError> {
    let fail = |reason: &str| WardrobeError::Design { garment: name.into(), reason: reason.into() };
    if armhole.len() < 8 {
        return Err(fail("armhole too short"));
    }
    let a = (elbow - shoulder).normalize();
    let e1 = (DVec3::Y - a * DVec3::Y.dot(a)).normalize();
    let e2 = a.cross(e1);
    let local = |p: DVec3| {
        let d = p - shoulder;
        let tau = d.dot(a);
        let q = DVec2::new(d.dot(e2), d.dot(e1));
        (tau, q.length(), q.x.atan2(q.y))
    };
    let polar: Vec<(f64, f64, f64)> = armhole.iter().map(|(p, _)| local(*p)).collect();
    let columns = armhole.len();
    let last = columns - 1;
    let mut psi_top: Vec<f64> = polar.iter().map(|p| p.2).collect();
    // Unwrap in the loop's own sense (increasing or decreasing).
    let sense = {
        let mut turn = 0.0;
        for c in 1..columns {
            let mut d = psi_top[c] - psi_top[c - 1];
            while d > std::f64::consts::PI {
                d -= std::f64::consts::TAU;
            }
            while d < -std::f64::consts::PI {
                d += std::f64::consts::TAU;
            }
            turn += d;
        }
        turn.signum()
    };
    for c in 1..columns {
        while (psi_top[c] - psi_top[c - 1]) * sense < -std::f64::consts::PI {
            psi_top[c] += sense * std::f64::consts::TAU;
        }
        while (psi_top[c] - psi_top[c - 1]) * sense > std::f64::consts::PI {
            psi_top[c] -= sense * std::f64::consts::TAU;
        }
    }
    psi_top[last] = psi_top[0] + sense * std::f64::consts::TAU;
    let psi_even: Vec<f64> = (0..columns).map(|c| psi_top[0] + sense * std::f64::consts::TAU * c as f64 / last as f64).collect();
    let length = (elbow - shoulder).length();
    let tau_hem = HEM_FRACTION * length;
    let tau_near = polar.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    if tau_near >= tau_hem - 0.01 {
        return Err(fail("the armhole reaches below the sleeve hem"));
    }
    let arm_side = |p: DVec3| if side == 0 { p.x > 0.05 } else { p.x < -0.05 };
    let section = |tau: f64| -> Vec<DVec2> {
        let origin = shoulder + a * tau;
        let mut points = Vec::new();
        for (t, tri) in body.bvh.triangles.iter().enumerate() {
            if !body.arm_triangle[t] {
                continue;
            }
            let p = tri.map(|v| body.bvh.positions[v as usize]);
            for (u, v) in [(p[0], p[1]), (p[1], p[2]), (p[2], p[0])] {
                let (du, dv) = ((u - origin).dot(a), (v - origin).dot(a));
                if du * dv < 0.0 {
                    let q = u + (v - u) * (du / (du - dv));
                    if arm_side(q) && (q - origin).length() < 0.12 {
                        let d = q - origin;
                        points.push(DVec2::new(d.dot(e2), d.dot(e1)));
                    }
                }
            }
        }
        convex_hull(points)
    };
    let mut grid: Vec<Vec<DVec3>> = vec![armhole.iter().map(|(p, _)| *p).collect()];
    let at = |tau: f64, psi: f64, rad: f64| {
        let d = direction(psi);
        shoulder + a * tau + (e2 * d.x + e1 * d.y) * rad
    };
    for r in 1..=ROWS {
        let common = tau_near + (tau_hem - tau_near) * r as f64 / ROWS as f64;
        // Quadratic levelling: the first rows leave the armhole quickly (no slivers there).
        let decay = (1.0 - r as f64 / CONVERGE_ROWS as f64).max(0.0).powi(2);
        let mut row = Vec::with_capacity(columns);
        let mut hulls: Vec<(f64, Vec<DVec2>)> = Vec::new();
        for (c, &(tau0, r0, _)) in polar.iter().enumerate() {
            let tau = if r == ROWS { tau_hem } else { common + (tau0 - tau_near) * decay };
            // Sections are cached per τ (after levelling all columns share it).
            let hull = match hulls.iter().find(|(t, _)| (*t - tau).abs() < 1e-12) {
                Some((_, h)) => h.clone(),
                None => {
                    let h = section(tau);
                    hulls.push((tau, h.clone()));
                    h
                }
            };
            // Angles and radii blend to the arm's within 5 cm along the bone, and within the
            // first rows whatever the τ step (the underarm leaves the torso side at once).
            let w = smoothstep((tau - tau0) / 0.05).max(smoothstep(r as f64 / BLEND_ROWS));
            let psi = psi_top[c] + (psi_even[c] - psi_top[c]) * w;
            // Close to the arm at the armhole (as close as the body is to the torso side, so
            // the underarm turns around the crease), full ease 4 cm down the sleeve.
            let ease = ARMHOLE_EASE + (EASE - ARMHOLE_EASE) * smoothstep((tau - tau_near) / EASE_LENGTH);
            let target = radial(&hull, DVec2::ZERO, psi).map_or(r0, |s| s + ease);
            let mut rad = r0 + (target - r0) * w;
            for _ in 0..12 {
                let (dist, inside) = body.clearance(at(tau, psi, rad));
                let signed = if inside { -dist } else { dist };
                if signed >= CLEARANCE {
                    break;
                }
                rad += CLEARANCE - signed + 0.0005;
            }
            row.push(at(tau, psi, rad));
        }
        row[last] = row[0];
        grid.push(row);
    }
    keep_clear(body, &mut grid);
    crate::develop::relax(&mut grid, &RELAXATION, &mut |grid| keep_clear(body, grid))?;
    let keys: Vec<Vec<(usize, usize)>> = (0..=ROWS)
        .map(|r| {
            (0..columns)
                .map(|c| match (r, c) {
                    (_, c) if c == last => (SLEEVE_KEY + side * 1000 + 500 + r, 0),
                    (0, c) => armhole[c].1,
                    (r, c) => (SLEEVE_KEY + side * 1000 + r, c),
                })
                .collect()
        })
        .collect();
    // Orientation: the normal of a quad in the sleeve's middle points away from the bone.
    let (r, c) = (ROWS / 2, columns / 2);
    let (p0, p1, p3) = (grid[r][c], grid[r][c + 1], grid[r + 1][c]);
    let normal = (p3 - p0).cross(p1 - p0);
    let d = p0 - shoulder;
    let flip = normal.dot(d - a * d.dot(a)) < 0.0;
    Ok(GridPanel { name: name.into(), points: grid, keys, flip })
}

/// Keeps the rows below the armhole off the skin: every vertex at least `CLEARANCE` away,
/// and wherever a quad's centre or an edge midpoint comes nearer than `SAMPLE_CLEARANCE` (a
/// long quad over a bulge, such as the front of the shoulder under the cap, dips into it
/// between clear vertices), its vertices move by the shortfall, away from the skin's
/// nearest point (in the armpit crease, "away from the bone" would be into the torso); a
/// few passes. The last column stays on the first.
fn keep_clear(body: &Body, grid: &mut [Vec<DVec3>]) {
    let (rows, columns) = (grid.len(), grid[0].len());
    let last = columns - 1;
    // Signed distance to the skin and the direction that increases it.
    let away = |q: DVec3| -> (f64, DVec3) {
        let Some(closest) = body.bvh.closest_point(q) else { return (f64::INFINITY, DVec3::ZERO) };
        let (dist, inside) = (closest.distance_squared.sqrt(), body.bvh.contains(q));
        let out = (q - closest.point).normalize_or_zero();
        if inside { (-dist, -out) } else { (dist, out) }
    };
    for _ in 0..12 {
        let mut push = vec![vec![DVec3::ZERO; columns]; rows];
        let add = |push: &mut Vec<Vec<DVec3>>, r: usize, c: usize, v: DVec3| {
            let p = &mut push[r][c];
            if v.length_squared() > p.length_squared() {
                *p = v;
            }
        };
        for r in 1..rows {
            for c in 0..last {
                let (d, out) = away(grid[r][c]);
                if d < CLEARANCE {
                    add(&mut push, r, c, out * (CLEARANCE - d + 0.0005));
                }
            }
        }
        for r in 0..rows - 1 {
            for c in 0..last {
                let corners = [grid[r][c], grid[r][c + 1], grid[r + 1][c], grid[r + 1][c + 1]];
                let samples = [
                    0.25 * (corners[0] + corners[1] + corners[2] + corners[3]),
                    0.5 * (corners[0] + corners[2]),
                    0.5 * (corners[1] + corners[3]),
                    0.5 * (corners[2] + corners[3]),
                    0.5 * (corners[0] + corners[3]),
                ];
                let (d, out) = samples.iter().map(|&q| away(q)).min_by(|x, y| x.0.total_cmp(&y.0)).unwrap_or((f64::INFINITY, DVec3::ZERO));
                if d < SAMPLE_CLEARANCE {
                    for (rr, cc) in [(r, c), (r, c + 1), (r + 1, c), (r + 1, c + 1)] {
                        if rr > 0 {
                            add(&mut push, rr, cc, out * (SAMPLE_CLEARANCE - d + 0.0005));
                        }
                    }
                }
            }
        }
        let mut moved = false;
        for r in 1..rows {
            if push[r][last].length_squared() > push[r][0].length_squared() {
                push[r][0] = push[r][last];
            }
            for c in 0..last {
                if push[r][c] != DVec3::ZERO {
                    grid[r][c] += push[r][c];
                    moved = true;
                }
            }
            grid[r][last] = grid[r][0];
        }
        if !moved {
            break;
        }
    }
}
