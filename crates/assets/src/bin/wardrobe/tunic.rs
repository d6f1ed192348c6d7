//! A loose sleeveless tunic to below the hips (paper Fig. 5/7): a tube body (front, two
//! back panels with side and centre back seams) from 3.5 cm under the armpits to the hem,
//! with 0.8 cm of ease at the top edge growing to 3.5 cm at the waist and hips, plus a strap over each shoulder, sewn to the body's top edge
//! in front and behind; the gaps between the straps and the side seams are the armholes,
//! the gap between the straps the scoop neckline.
//!
//! A strap column runs in the vertical plane through a front top-edge vertex P_f and its
//! back partner P_b (same angle from the side): polar coordinates (s, t) around their
//! midpoint c, s along u = unit(P_f − P_b), t up; its radius over the shoulder is the
//! convex hull of the body's cut by that plane (arms and head left out) together with
//! P_f and P_b, plus an ease that vanishes at the ends (so the strap meets the body's top
//! edge exactly), pushed out to the clearance. Her right strap is the mirror image of her
//! left one, so the garment is exactly symmetric.

use glam::{DVec2, DVec3};
use serde_json::json;

use crate::body::Body;
use crate::error::WardrobeError;
use crate::garments::{Garment, Layer};
use crate::panels::{GridPanel, PanelCut};
use crate::profile::{build, Profile};
use crate::seams::{derive, Seam};
use crate::section::{convex_hull, radial};

/// Strap rows over the shoulder (front half + back half): the tunic's narrow straps, the
/// t-shirt's wide yokes (their outer columns are close together: shorter rows keep the
/// triangles well shaped).
const STRAP_ROWS: usize = 32;
const YOKE_ROWS: usize = 40;
/// Weld-key rows of strap vertices (far from any tube row).
const STRAP_KEY: usize = 1_000_000;

fn plane_points(body: &Body, c: DVec3, u: DVec3, top: f64) -> Vec<DVec2> {
    let normal = DVec3::new(u.z, 0.0, -u.x);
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
                if q.y > c.y && q.y < top {
                    points.push(DVec2::new((q - c).dot(u), q.y - c.y));
                }
            }
        }
    }
    points
}

pub fn tunic(body: &Body) -> Result<Garment, WardrobeError> {
    top(body, false)
}

pub fn t_shirt(body: &Body) -> Result<Garment, WardrobeError> {
    top(body, true)
}

fn top(body: &Body, sleeves: bool) -> Result<Garment, WardrobeError> {
    let id = if sleeves { "t-shirt" } else { "tunic" };
    let l = body.levels;
    let n = 128;
    // The t-shirt's armhole bottom is just under the armpit crease (its sleeve's underside
    // then runs along the arm, no shelf); the tunic's armhole is open.
    let top = l.armpit - if sleeves { 0.006 } else { 0.018 };
    let hem = if sleeves { l.hip + 0.02 } else { l.hip - 0.05 };
    let profile = Profile {
        breaks: vec![top, hem],
        step: 0.012,
        columns: n,
        ease: if sleeves {
            vec![(top, 0.005), (l.bust, 0.012), (l.waist, 0.02), (l.hip, 0.02)]
        } else {
            vec![(top, 0.008), (l.bust, 0.02), (l.waist, 0.035), (l.hip, 0.035)]
        },
        flare_from: l.hip,
        flare_slope: 0.08,
        ruffle: None,
        clearance: 0.004,
    };
    let (tube, rows) = build(body, &profile, None, id)?;
    let last = rows[1];
    let cuts = vec![
        PanelCut { name: "front".into(), first_column: 3 * n / 4, last_column: n + n / 4, first_row: 0, last_row: last },
        PanelCut { name: "back-left".into(), first_column: n / 4, last_column: n / 2, first_row: 0, last_row: last },
        PanelCut { name: "back-right".into(), first_column: n / 2, last_column: 3 * n / 4, first_row: 0, last_row: last },
    ];
    let mut seams: Vec<Seam> = derive(&cuts, n, &|_| "seam".into());

    // Her left strap: front columns whose top-edge vertex lies between neck and shoulder.
    let strap_columns: Vec<usize> = if sleeves {
        (1..n / 4 - 6).filter(|&j| tube.position(0, j).x >= 0.065).collect()
    } else {
        (1..n / 4).filter(|&j| (0.065..=0.125).contains(&tube.position(0, j).x)).collect()
    };
    if strap_columns.len() < 3 {
        return Err(WardrobeError::Design { garment: id.into(), reason: "no room for shoulder straps".into() });
    }
    let shoulder_top = l.armpit + 0.25;
    let strap_rows = if sleeves { YOKE_ROWS } else { STRAP_ROWS };
    let mut grid: Vec<Vec<DVec3>> = vec![Vec::new(); strap_rows + 1];
    for &j in &strap_columns {
        let (front, back) = (tube.position(0, j), tube.position(0, n / 2 - j));
        let c = 0.5 * (front + back);
        let u = (front - back).normalize();
        let half = front.distance(c);
        let mut points = plane_points(body, c, u, shoulder_top);
        points.push(DVec2::new(half, 0.0));
        points.push(DVec2::new(-half, 0.0));
        let hull = convex_hull(points);
        for (i, row) in grid.iter_mut().enumerate() {
            let phi = std::f64::consts::PI * i as f64 / strap_rows as f64;
            let at = |r: f64| c + (u * phi.cos() + DVec3::Y * phi.sin()) * r;
            if i == 0 || i == strap_rows {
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
    let half = strap_rows / 2;
    let mut extra = Vec::new();
    let (mut sleeve_names, mut sleeve_panels): (Vec<String>, Vec<GridPanel>) = (Vec::new(), Vec::new());
    for side in 0..2 {
        let mirror = |p: DVec3| if side == 0 { p } else { DVec3::new(-p.x, p.y, p.z) };
        let (label, back_panel) = if side == 0 { ("left", "back-left") } else { ("right", "back-right") };
        let front_column = |j: usize| if side == 0 { j } else { n - j };
        let back_column = |j: usize| if side == 0 { n / 2 - j } else { n / 2 + j };
        let key = |i: usize, k: usize| {
            if i == 0 {
                (0, front_column(strap_columns[k]))
            } else if i == strap_rows {
                (0, back_column(strap_columns[k]))
            } else {
                (STRAP_KEY + side * 1000 + i, k)
            }
        };
        for (part, range) in [("front", 0..=half), ("back", half..=strap_rows)] {
            let points: Vec<Vec<DVec3>> = range.clone().map(|i| grid[i].iter().map(|&p| mirror(p)).collect()).collect();
            let keys: Vec<Vec<(usize, usize)>> = range.clone().map(|i| (0..strap_columns.len()).map(|k| key(i, k)).collect()).collect();
            // Orientation: the first triangle's normal must point away from the strap's centre line.
            let (a, b, d) = (points[0][0], points[0][1], points[1][0]);
            let normal = (d - a).cross(b - a);
            let c = {
                let j = strap_columns[0];
                mirror(0.5 * (tube.position(0, j) + tube.position(0, n / 2 - j)))
            };
            let flip = normal.dot(a + d - 2.0 * c) < 0.0;
            extra.push(GridPanel { name: format!("{label}-strap-{part}"), points, keys, flip });
        }
        if sleeves {
            // The armhole, starting at the side seam's top and going round through the front:
            // the tube's top edge from the side towards the front strap, the strap's outer
            // edge over the shoulder, the tube's top edge from the back strap to the side.
            let k_last = strap_columns.len() - 1;
            let j_last = strap_columns[k_last];
            let mut armhole: Vec<(DVec3, (usize, usize))> = Vec::new();
            for j in (j_last..=n / 4).rev() {
                armhole.push((mirror(tube.position(0, j)), (0, front_column(j))));
            }
            for i in 1..strap_rows {
                armhole.push((mirror(grid[i][k_last]), key(i, k_last)));
            }
            for j in (n / 4..=n / 2 - j_last).rev() {
                armhole.push((mirror(tube.position(0, j)), (0, if side == 0 { j } else { n - j })));
            }
            let arm = |name: &str| {
                let p = body.joints.get(&format!("{name}_l")).copied().unwrap_or(DVec3::ZERO);
                mirror(p)
            };
            let sleeve = crate::sleeve::sleeve(body, &armhole, arm("upperarm"), arm("lowerarm"), side, &format!("{label}-sleeve"))?;
            // Two pieces, cut over the shoulder point (the shoulder seam's end) and under
            // the arm: each half is close to developable (L² stretch ≤ 1.01).
            let over_shoulder = n / 4 - j_last + half;
            let halves = [("front", 0..=over_shoulder), ("back", over_shoulder..=armhole.len() - 1)].map(|(part, range)| GridPanel {
                name: format!("{label}-sleeve-{part}"),
                points: sleeve.points.iter().map(|row| row[range.clone()].to_vec()).collect(),
                keys: sleeve.keys.iter().map(|row| row[range.clone()].to_vec()).collect(),
                flip: sleeve.flip,
            });
            let [front_half, back_half] = [halves[0].name.clone(), halves[1].name.clone()];
            seams.push(Seam { name: format!("{label} front armhole seam"), panels: [front_half.clone(), "front".into()] });
            seams.push(Seam { name: format!("{label} sleeve seam"), panels: [front_half.clone(), back_half.clone()] });
            seams.push(Seam { name: format!("{label} back sleeve cap seam"), panels: [back_half.clone(), format!("{label}-strap-back")] });
            seams.push(Seam { name: format!("{label} back armhole seam"), panels: [back_half.clone(), back_panel.into()] });
            sleeve_names.extend([front_half, back_half]);
            sleeve_panels.extend(halves);
        }
        if sleeves {
            seams.push(Seam { name: format!("{label} shoulder seam"), panels: ["front".into(), format!("{label}-strap-back")] });
        } else {
            seams.push(Seam { name: format!("{label} front strap seam"), panels: [format!("{label}-strap-front"), "front".into()] });
            seams.push(Seam { name: format!("{label} shoulder seam"), panels: [format!("{label}-strap-front"), format!("{label}-strap-back")] });
        }
        seams.push(Seam { name: format!("{label} back strap seam"), panels: [format!("{label}-strap-back"), back_panel.into()] });
    }
    if sleeves {
        // One front panel from the hem over the shoulders (no yoke seam): the tube's front
        // columns joined with both front yokes at their shared top-edge vertices.
        let front = &cuts[0];
        let grid = GridPanel {
            name: "front".into(),
            points: (front.first_row..=front.last_row).map(|r| (front.first_column..=front.last_column).map(|c| tube.position(r, c)).collect()).collect(),
            keys: (front.first_row..=front.last_row).map(|r| (front.first_column..=front.last_column).map(|c| (r, c % n)).collect()).collect(),
            flip: false,
        };
        let (yokes, backs): (Vec<GridPanel>, Vec<GridPanel>) = extra.into_iter().partition(|p| p.name.ends_with("-front"));
        let mut joined = vec![("front".to_owned(), std::iter::once(grid).chain(yokes).collect::<Vec<_>>())];
        joined.extend(sleeve_panels.into_iter().map(|p| (p.name.clone(), vec![p])));
        let mut tight: Vec<String> = vec!["front".into()];
        tight.extend(backs.iter().map(|p| p.name.clone()));
        return Ok(Garment {
            id: id.into(),
            name: "T-shirt: front, two back panels, shoulder yokes, short set-in sleeves".into(),
            layers: vec![Layer {
                name: id.into(),
                tube,
                cuts: cuts[1..].to_vec(),
                seams,
                material: ("heather grey jersey".into(), [0.55, 0.56, 0.58, 1.0]),
                extra_panels: backs,
                joined_panels: joined,
                design: json!({
                    "hem_height_m": hem,
                    "hem_reference": "hip",
                    "neckline": "scoop, between the yokes",
                    "sleeves": sleeve_names,
                    "tight": [{ "panels": tight, "height_range_m": [l.armpit + 0.10, shoulder_top], "max_offset_m": 0.02, "median_offset_max_m": 0.012 }],
                    "loose": [{ "panels": ["front", "back-left", "back-right"], "median_offset_min_m": 0.01 }],
                }),
            }],
        });
    }
    let straps: Vec<String> = extra.iter().map(|p| p.name.clone()).collect();
    let design = json!({
        "hem_height_m": hem,
        "hem_reference": "hip",
        "neckline": "scoop, between the straps",
        "armholes": "between the straps and the side seams",
        "tight": [{ "panels": straps, "height_range_m": [l.armpit + 0.10, shoulder_top], "max_offset_m": 0.02, "median_offset_max_m": 0.012 }],
        "loose": [{ "panels": ["front", "back-left", "back-right"], "median_offset_min_m": 0.02 }],
    });
    let layer = Layer {
        name: "tunic".into(),
        tube,
        cuts,
        seams,
        material: ("sage linen".into(), [0.45, 0.55, 0.42, 1.0]),
        extra_panels: extra,
        joined_panels: Vec::new(),
        design,
    };
    Ok(Garment { id: "tunic".into(), name: "Loose sleeveless tunic to the hips, with shoulder straps".into(), layers: vec![layer] })
}
