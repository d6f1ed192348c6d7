//! Straight trousers (paper Table 1's pants): four panels (left/right front, left/right
//! back) running from the waistband to the hem, sewn at the side seams (outseams), the
//! inseams, the centre front and centre back (crotch) seams.
//!
//! Geometry: a pelvis tube (waistband tight, easing to the hips) down to just above the
//! crotch; under it a crotch curve in the plane x = 0 from the tube's front centre F
//! under the body to its back centre B (convex hull of the body's cut by that plane plus
//! ease, the strap construction of `tunic` turned downwards); each leg is then lofted from
//! its top loop (half the tube's bottom ring plus the crotch curve) to horizontal leg
//! sections around the thigh/calf bone axis (convex hull of that leg's section plus ease,
//! never narrowing below the knee: a straight leg), rows spaced evenly from the top loop
//! to the level hem. Her right leg is the mirror image of her left one.

use glam::{DVec2, DVec3};
use serde_json::json;

use crate::body::Body;
use crate::error::WardrobeError;
use crate::garments::{Garment, Layer};
use crate::panels::GridPanel;
use crate::profile::{build, Profile};
use crate::seams::Seam;
use crate::section::{convex_hull, direction, radial, section_points};
use crate::tube::Tube;

const BRIDGE_KEY: usize = 2_000_000;
const LEG_KEY: usize = 3_000_000;
/// Crotch curve segments (front half + back half).
const BRIDGE: usize = 16;
/// Leg rows over which the uneven top loop levels out.
const CONVERGE_ROWS: usize = 6;

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The leg axis (x, z) at height y: the thigh and calf bones, piecewise linear in y.
fn leg_axis(chain: &[DVec3], y: f64) -> DVec2 {
    for w in chain.windows(2) {
        let (a, b) = (w[0], w[1]);
        if y <= a.y && y >= b.y {
            let s = (a.y - y) / (a.y - b.y).max(1e-9);
            let p = a + (b - a) * s;
            return DVec2::new(p.x, p.z);
        }
    }
    let p = if y > chain[0].y { chain[0] } else { chain[chain.len() - 1] };
    DVec2::new(p.x, p.z)
}

fn tube_grid(tube: &Tube, rows: std::ops::RangeInclusive<usize>, columns: std::ops::RangeInclusive<usize>) -> GridPanel {
    let n = tube.columns;
    let points = rows.clone().map(|r| columns.clone().map(|c| tube.position(r, c)).collect()).collect();
    let keys = rows.map(|r| columns.clone().map(|c| (r, c % n)).collect()).collect();
    GridPanel { name: String::new(), points, keys, flip: false }
}

pub fn trousers(body: &Body) -> Result<Garment, WardrobeError> {
    trousers_or_overall(body, false)
}

pub fn overall(body: &Body) -> Result<Garment, WardrobeError> {
    trousers_or_overall(body, true)
}

fn trousers_or_overall(body: &Body, bib: bool) -> Result<Garment, WardrobeError> {
    let id = if bib { "overall" } else { "trousers" };
    let fail = |reason: &str| WardrobeError::Design { garment: id.into(), reason: reason.into() };
    let l = body.levels;
    let n = 96;
    let band_top = l.waist + 0.015;
    let band_bottom = l.waist - 0.025;
    let y_c = l.crotch + 0.008;
    let bib_top = l.bust - 0.03;
    let mut breaks = vec![band_top, band_bottom, y_c];
    let mut ease = vec![(band_top, 0.003), (band_bottom, 0.003), (l.hip, 0.012)];
    if bib {
        breaks.insert(0, bib_top);
        ease.insert(0, (bib_top, 0.008));
    }
    let profile = Profile {
        breaks,
        step: 0.012,
        columns: n,
        ease,
        flare_from: l.hip.min(y_c),
        flare_slope: 0.0,
        ruffle: None,
        clearance: 0.003,
    };
    let (tube, rows) = build(body, &profile, None, id)?;
    let band_row = if bib { rows[1] } else { 0 };
    let bottom = rows[rows.len() - 1];
    let joint = |name: &str| body.joints.get(name).copied().ok_or_else(|| fail(&format!("no {name} joint")));
    let chain = [joint("thigh_l")?, joint("calf_l")?, joint("foot_l")?];
    let hem = joint("foot_l")?.y + 0.03;

    // The crotch curve, F (front centre) → under the body → B (back centre), in x = 0.
    let (front, back) = (tube.position(bottom, 0), tube.position(bottom, n / 2));
    let m = 0.5 * (front + back);
    let u = (front - back).normalize();
    let mut points = Vec::new();
    for tri in &body.bvh.triangles {
        let p = tri.map(|v| body.bvh.positions[v as usize]);
        for (a, b) in [(p[0], p[1]), (p[1], p[2]), (p[2], p[0])] {
            if a.x * b.x < 0.0 {
                let q = a + (b - a) * (a.x / (a.x - b.x));
                if q.y < m.y && q.y > l.crotch - 0.06 {
                    points.push(DVec2::new((q - m).dot(u), m.y - q.y));
                }
            }
        }
    }
    let half = front.distance(m);
    points.push(DVec2::new(half, 0.0));
    points.push(DVec2::new(-half, 0.0));
    let hull = convex_hull(points);
    // Sample the curve evenly in horizontal distance (not in angle), so its steep ends
    // under F and B get few points: the legs are lofted downwards from it.
    let dense = 2000;
    let curve: Vec<DVec2> = (0..=dense)
        .map(|k| {
            let phi = std::f64::consts::PI * k as f64 / dense as f64;
            radial(&hull, DVec2::ZERO, std::f64::consts::FRAC_PI_2 - phi).unwrap_or(half) * DVec2::new(phi.cos(), phi.sin())
        })
        .collect();
    // Cumulative |Δs| + 0.4 |Δt|: mostly horizontal spacing, some points on the steep ends.
    let mut length = vec![0.0; dense + 1];
    for k in 1..=dense {
        let d = curve[k] - curve[k - 1];
        length[k] = length[k - 1] + d.x.abs() + 0.4 * d.y.abs();
    }
    let total = length[dense];
    let phis: Vec<f64> = (0..=BRIDGE)
        .map(|i| {
            let target = total * i as f64 / BRIDGE as f64;
            let k = length.iter().position(|&s| s >= target - 1e-12).unwrap_or(dense);
            std::f64::consts::PI * k as f64 / dense as f64
        })
        .collect();
    let mut bridge = Vec::with_capacity(BRIDGE + 1);
    for (i, &phi) in phis.iter().enumerate() {
        let at = |r: f64| m + (u * phi.cos() - DVec3::Y * phi.sin()) * r;
        if i == 0 || i == BRIDGE {
            bridge.push(if i == 0 { front } else { back });
            continue;
        }
        let mut r = radial(&hull, DVec2::ZERO, std::f64::consts::FRAC_PI_2 - phi).unwrap_or(half) + 0.008 * phi.sin().sqrt();
        for _ in 0..12 {
            let (d, inside) = body.clearance(at(r));
            let signed = if inside { -d } else { d };
            if signed >= 0.004 {
                break;
            }
            r += 0.004 - signed + 0.0005;
        }
        bridge.push(at(r));
    }

    // Her left leg's top loop, in increasing angle around the leg axis: crotch point C, the
    // front half of the crotch curve up to F, the tube's left half F → B, the back half
    // of the crotch curve down to C again.
    let mid = BRIDGE / 2;
    let mut top: Vec<(DVec3, (usize, usize))> = Vec::new();
    for i in (1..=mid).rev() {
        top.push((bridge[i], (BRIDGE_KEY, i)));
    }
    for c in 0..=n / 2 {
        top.push((tube.position(bottom, c), (bottom, c)));
    }
    for i in (mid..BRIDGE).rev() {
        top.push((bridge[i], (BRIDGE_KEY, i)));
    }
    let columns = top.len();
    let last = columns - 1;
    let leg_rows = ((y_c - hem) / 0.015).ceil() as usize;
    // Radius and angle of every top point around the axis at its height.
    let polar: Vec<(f64, f64, f64)> = top
        .iter()
        .map(|(p, _)| {
            let axis = leg_axis(&chain, p.y);
            let d = DVec2::new(p.x, p.z) - axis;
            (p.y, d.length(), d.x.atan2(d.y))
        })
        .collect();
    // Angles unwrapped to increase once around; below the top they blend towards evenly
    // spaced angles, so stacked top points (the crotch curve runs steeply down from F and
    // B) spread out instead of making slivers.
    let mut psi_top: Vec<f64> = polar.iter().map(|p| p.2).collect();
    for c in 1..columns {
        while psi_top[c] < psi_top[c - 1] - std::f64::consts::PI {
            psi_top[c] += std::f64::consts::TAU;
        }
    }
    psi_top[last] = psi_top[0] + std::f64::consts::TAU;
    let psi_even: Vec<f64> = (0..columns).map(|c| psi_top[0] + std::f64::consts::TAU * c as f64 / last as f64).collect();
    let mut leg: Vec<Vec<DVec3>> = vec![top.iter().map(|(p, _)| *p).collect()];
    let mut previous: Vec<f64> = polar.iter().map(|p| p.1).collect();
    for r in 1..=leg_rows {
        // Rows converge within a few rows from the uneven top loop to common levels (a long
        // common offset would shear whole columns into slivers).
        let lowest_top = polar.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let common = lowest_top + (hem - lowest_top) * r as f64 / leg_rows as f64;
        let decay = (1.0 - r as f64 / CONVERGE_ROWS as f64).max(0.0);
        let row_heights: Vec<f64> = polar.iter().map(|&(y0, _, _)| common + (y0 - lowest_top) * decay).collect();
        let mut row = Vec::with_capacity(columns);
        for (c, &(y0, r0, _)) in polar.iter().enumerate() {
            let y = if r == leg_rows { hem } else { row_heights[c] };
            let axis = leg_axis(&chain, y);
            let hull = convex_hull(section_points(body, y, true, &|q| q.x > 0.0));
            let w = smoothstep((y0 - y) / 0.12);
            let psi = psi_top[c] + (psi_even[c] - psi_top[c]) * w;
            let section = radial(&hull, axis, psi).ok_or_else(|| fail("a leg section does not contain the leg axis"))?;
            let ease = if y > l.knee { 0.018 } else { 0.02 };
            let mut rad = r0 + (section + ease - r0) * w;
            if y < l.knee {
                rad = rad.max(previous[c]);
            }
            let at = |rad: f64| {
                let d = direction(psi);
                DVec3::new(axis.x + d.x * rad, y, axis.y + d.y * rad)
            };
            for _ in 0..12 {
                let (dist, inside) = body.clearance(at(rad));
                let signed = if inside { -dist } else { dist };
                if signed >= 0.004 {
                    break;
                }
                rad += 0.004 - signed + 0.0005;
            }
            previous[c] = rad;
            row.push(at(rad));
        }
        // The inseam: first and last columns are the same points.
        row[last] = row[0];
        leg.push(row);
    }
    let leg_key = |side: usize, r: usize, c: usize| -> (usize, usize) {
        if r == 0 {
            let (_, (kr, kc)) = top[c];
            if kr == bottom && side == 1 {
                return (kr, (n - kc) % n);
            }
            return (kr, kc);
        }
        (LEG_KEY + side * 10_000 + r, if c == last { 0 } else { c })
    };
    let side_column = mid + n / 4;
    let mut panels: Vec<(String, Vec<GridPanel>)> = Vec::new();
    for side in 0..2 {
        let label = if side == 0 { "left" } else { "right" };
        let mirror = |p: DVec3| if side == 0 { p } else { DVec3::new(-p.x, p.y, p.z) };
        let leg_grid = |range: std::ops::RangeInclusive<usize>| GridPanel {
            name: String::new(),
            points: leg.iter().map(|row| range.clone().map(|c| mirror(row[c])).collect()).collect(),
            keys: (0..leg.len()).map(|r| range.clone().map(|c| leg_key(side, r, c)).collect()).collect(),
            flip: side == 1,
        };
        let (front_cols, back_cols) = if side == 0 { (0..=n / 4, n / 4..=n / 2) } else { (3 * n / 4..=n, n / 2..=3 * n / 4) };
        panels.push((format!("{label}-front"), vec![tube_grid(&tube, band_row..=bottom, front_cols), leg_grid(0..=side_column)]));
        panels.push((format!("{label}-back"), vec![tube_grid(&tube, band_row..=bottom, back_cols), leg_grid(side_column..=last)]));
    }
    let seam = |name: &str, a: &str, b: &str| Seam { name: name.into(), panels: [a.into(), b.into()] };
    let seams = vec![
        seam("left side seam", "left-front", "left-back"),
        seam("right side seam", "right-front", "right-back"),
        seam("centre front seam", "left-front", "right-front"),
        seam("centre back seam", "left-back", "right-back"),
    ];
    let mut seams = seams;
    let mut extra_panels = Vec::new();
    let mut strap_names = Vec::new();
    if bib {
        // The bib reaches the straps: columns whose top-edge vertex lies 6.5–11.5 cm from
        // the centre line (between the neck and the shoulder joint).
        let strap_columns: Vec<usize> = (1..n / 4).filter(|&j| (0.065..=0.115).contains(&tube.position(0, j).x)).collect();
        let (Some(&first), Some(&half_width)) = (strap_columns.first(), strap_columns.last()) else {
            return Err(fail("no room for the straps on the bib"));
        };
        panels.push(("bib".into(), vec![tube_grid(&tube, 0..=band_row, n - half_width..=n + half_width)]));
        seams.push(seam("left bib seam", "bib", "left-front"));
        seams.push(seam("right bib seam", "bib", "right-front"));
        for side in 0..2 {
            let label = if side == 0 { "left" } else { "right" };
            let strap = crate::strap::strap(body, &tube, 0, band_row, first..=half_width, side, l.armpit + 0.25)?;
            strap_names.push(strap.name.clone());
            seams.push(Seam { name: format!("{label} bib strap seam"), panels: [strap.name.clone(), "bib".into()] });
            let back = if side == 0 { "left-back" } else { "right-back" };
            seams.push(Seam { name: format!("{label} back strap seam"), panels: [strap.name.clone(), back.into()] });
            extra_panels.push(strap);
        }
    }
    let names: Vec<String> = panels.iter().map(|p| p.0.clone()).filter(|p| p != "bib").collect();
    let design = json!({
        "hem_height_m": hem,
        "hem_reference": "ankle (foot joint + 3 cm)",
        "waist_height_m": l.waist,
        "inseams": "the left and right side seams join front and back at the outseam; each panel's inner edge is the inseam, closed with its partner panel",
        "tight": [{ "panels": names.clone(), "height_range_m": [band_bottom, band_top + 0.001], "max_offset_m": 0.012, "median_offset_max_m": 0.006 }],
        "loose": [{ "panels": names, "median_offset_min_m": 0.012 }],
    });
    seams.push(seam("left inseam", "left-front", "left-back"));
    seams.push(seam("right inseam", "right-front", "right-back"));
    let mut design = design;
    if bib {
        design["bib_top_m"] = json!(bib_top);
        design["tight"].as_array_mut().map(|t| {
            t.push(json!({ "panels": strap_names, "height_range_m": [l.armpit + 0.10, l.armpit + 0.25], "max_offset_m": 0.02, "median_offset_max_m": 0.012 }))
        });
    }
    let (name, material) = if bib {
        ("Overall: straight trousers with a bib and shoulder straps".to_owned(), ("denim".to_owned(), [0.20, 0.30, 0.50, 1.0]))
    } else {
        ("Straight trousers: four panels, side seams, inseams, crotch seams".to_owned(), ("charcoal wool".to_owned(), [0.16, 0.16, 0.18, 1.0]))
    };
    Ok(Garment {
        id: id.into(),
        name,
        layers: vec![Layer {
            name: id.into(),
            tube,
            cuts: Vec::new(),
            seams,
            material,
            extra_panels,
            joined_panels: panels,
            design,
        }],
    })
}
