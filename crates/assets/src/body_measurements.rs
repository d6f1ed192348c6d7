//! Body measurements of a standing character, taken from its mesh the way a tailor's tape
//! would: height, and bust, waist and hip girths (DATA.md, "Characters measured").
//!
//! - height: the vertical extent of the body mesh;
//! - girth at a level y: the perimeter of the convex hull of the torso's loop of the
//!   horizontal cross-section at y. The torso's loop is the one that winds around the
//!   spine axis (the polyline through the pelvis, spine and neck joint heads), so arm,
//!   hand and leg loops are left out;
//! - armpit: scanning down from the shoulder joints, the first level where both arms are
//!   loops of their own, left and right of the torso's loop;
//! - crotch: the lowest level from which the torso's loop exists all the way up to the armpit;
//! - waist: the girth at the natural waist, the level of the lumbar joint (`spine_02` head).
//!   The brief's "smallest girth between bust and hip" was tried first: it puts a pregnant
//!   woman's waist under her breasts (69 cm instead of DATA.md's 86) and the fat man's under
//!   his chest, and on the slim woman it finds a 65 cm pinch 7 cm above the natural waist,
//!   where DATA.md has 71.2; the joint level agrees with DATA.md within 2.6 cm for the cast;
//! - bust: the largest girth between the lower thorax (`spine_03` head; from the waist, a
//!   belly would win) and the armpit less [`ARMPIT_MARGIN`] of the height (right under the
//!   armpit the torso's loop still carries the armpit folds);
//! - hip: the largest girth between the crotch and the hip joint line (`pelvis` head), so a
//!   belly (pregnant woman, fat man) is not taken for the hips.
//!
//! Levels are sampled every [`LEVEL_STEP`] metres from the knees to the shoulders.

use glam::{DVec2, DVec3};

use crate::bone_placement::PlacedBone;
use crate::convex_hull::convex_hull_perimeter;
use crate::cross_section::cross_section;

/// Spacing of the sampled levels, metres.
pub const LEVEL_STEP: f64 = 0.002;

/// The bust is searched up to this fraction of the body height below the armpit.
pub const ARMPIT_MARGIN: f64 = 0.0125;

/// The joint whose head marks the natural waist.
pub const WAIST_JOINT: &str = "spine_02";

/// The joint whose head marks the bottom of the bust search.
pub const BUST_BOTTOM_JOINT: &str = "spine_03";

/// The joint whose head marks the hip joint line, the top of the hip search.
pub const HIP_TOP_JOINT: &str = "pelvis";

/// The joints whose heads make the spine axis, bottom to top (game_engine rig names).
pub const SPINE_JOINTS: [&str; 5] = ["pelvis", "spine_01", "spine_02", "spine_03", "neck_01"];

/// Why a measurement could not be taken.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeasureError {
    #[error("the rig lacks joint '{0}'")]
    MissingJoint(String),
    #[error("{0}")]
    NotFound(String),
}

/// One sampled level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorsoLevel {
    pub y: f64,
    /// Torso girth, if a loop winds around the spine axis here.
    pub girth: Option<f64>,
    /// Both arms are loops of their own beside the torso.
    pub arms_apart: bool,
}

/// The measurements, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyMeasurements {
    pub height: f64,
    pub bust: f64,
    pub waist: f64,
    pub hip: f64,
    pub bust_level: f64,
    pub waist_level: f64,
    pub hip_level: f64,
    pub crotch_level: f64,
    pub armpit_level: f64,
    /// Height of the lowest body point (the soles).
    pub floor: f64,
}

fn joint_head(bones: &[PlacedBone], name: &str) -> Result<DVec3, MeasureError> {
    bones.iter().find(|b| b.name == name).map(|b| b.head).ok_or_else(|| MeasureError::MissingJoint(name.to_owned()))
}

/// The spine axis point (x, z) at height `y`: linear along the spine polyline, clamped at its ends.
fn spine_point(axis: &[DVec3], y: f64) -> DVec2 {
    let xz = |p: DVec3| DVec2::new(p.x, p.z);
    if y <= axis[0].y {
        return xz(axis[0]);
    }
    for pair in axis.windows(2) {
        if y <= pair[1].y {
            let t = (y - pair[0].y) / (pair[1].y - pair[0].y).max(1e-12);
            return xz(pair[0].lerp(pair[1], t));
        }
    }
    xz(axis[axis.len() - 1])
}

/// The girth and arm test at one level.
pub fn torso_level(positions: &[DVec3], triangles: &[[u32; 3]], axis: &[DVec3], y: f64) -> TorsoLevel {
    let loops = cross_section(positions, triangles, y);
    let spine = spine_point(axis, y);
    let torso = loops
        .iter()
        .filter(|l| l.winding_number(spine) != 0)
        .map(|l| (convex_hull_perimeter(&l.points), l))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match torso {
        None => TorsoLevel { y, girth: None, arms_apart: false },
        Some((girth, torso_loop)) => {
            let (left, right) = (torso_loop.max_x(), torso_loop.min_x());
            let left_arm = loops.iter().any(|l| l.min_x() > left);
            let right_arm = loops.iter().any(|l| l.max_x() < right);
            TorsoLevel { y, girth: Some(girth), arms_apart: left_arm && right_arm }
        }
    }
}

/// The torso profile from the knees to the shoulders.
pub fn torso_profile(positions: &[DVec3], triangles: &[[u32; 3]], bones: &[PlacedBone]) -> Result<Vec<TorsoLevel>, MeasureError> {
    let axis: Vec<DVec3> = SPINE_JOINTS.iter().map(|n| joint_head(bones, n)).collect::<Result<_, _>>()?;
    let knees = 0.5 * (joint_head(bones, "calf_l")?.y + joint_head(bones, "calf_r")?.y);
    let shoulders = 0.5 * (joint_head(bones, "upperarm_l")?.y + joint_head(bones, "upperarm_r")?.y);
    let count = ((shoulders - knees) / LEVEL_STEP).floor().max(0.0) as usize;
    Ok((0..=count).map(|k| torso_level(positions, triangles, &axis, knees + k as f64 * LEVEL_STEP)).collect())
}

/// Height and girths of a body mesh (closed, Y up, metres) with its placed skeleton.
pub fn measure_body(positions: &[DVec3], triangles: &[[u32; 3]], bones: &[PlacedBone]) -> Result<BodyMeasurements, MeasureError> {
    let floor = positions.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let top = positions.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    let profile = torso_profile(positions, triangles, bones)?;
    let not_found = |what: &str| MeasureError::NotFound(what.to_owned());

    let armpit = (0..profile.len()).rev().find(|&k| profile[k].arms_apart && profile[k].girth.is_some()).ok_or_else(|| not_found("no level below the shoulders has both arms apart from the torso"))?;
    let mut crotch = armpit;
    while crotch > 0 && profile[crotch - 1].girth.is_some() {
        crotch -= 1;
    }
    if armpit - crotch < 20 {
        return Err(not_found("the torso between crotch and armpit is too short"));
    }
    let girth = |k: usize| profile[k].girth.unwrap_or(0.0);
    let level_index = |y: f64| -> usize { (((y - profile[0].y) / LEVEL_STEP).round().max(0.0) as usize).clamp(crotch, armpit) };
    let waist = level_index(joint_head(bones, WAIST_JOINT)?.y);
    let bust_top = level_index(profile[armpit].y - ARMPIT_MARGIN * (top - floor)).max(waist);
    let hip_top = level_index(joint_head(bones, HIP_TOP_JOINT)?.y).min(waist);
    let largest = |range: std::ops::RangeInclusive<usize>| range.max_by(|&a, &b| girth(a).total_cmp(&girth(b)).then(b.cmp(&a)));
    let bust_bottom = level_index(joint_head(bones, BUST_BOTTOM_JOINT)?.y).max(waist).min(bust_top);
    let bust = largest(bust_bottom..=bust_top).ok_or_else(|| not_found("no bust level"))?;
    let hip = largest(crotch..=hip_top).ok_or_else(|| not_found("no hip level"))?;
    Ok(BodyMeasurements {
        height: top - floor,
        bust: girth(bust),
        waist: girth(waist),
        hip: girth(hip),
        bust_level: profile[bust].y,
        waist_level: profile[waist].y,
        hip_level: profile[hip].y,
        crotch_level: profile[crotch].y,
        armpit_level: profile[armpit].y,
        floor,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Adds an axis-aligned box `[min, max]` as 12 outward triangles.
    fn add_box(positions: &mut Vec<DVec3>, triangles: &mut Vec<[u32; 3]>, min: DVec3, max: DVec3) {
        let base = positions.len() as u32;
        for i in 0..8 {
            let pick = |bit: usize, lo: f64, hi: f64| if i >> bit & 1 == 1 { hi } else { lo };
            positions.push(DVec3::new(pick(0, min.x, max.x), pick(1, min.y, max.y), pick(2, min.z, max.z)));
        }
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        triangles.extend(quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).map(|t: [u32; 3]| t.map(|k| k + base)));
    }

    fn bone(name: &str, y: f64) -> PlacedBone {
        PlacedBone { name: name.into(), parent: None, head: DVec3::new(0.0, y, 0.0), tail: DVec3::new(0.0, y + 0.05, 0.0) }
    }

    /// A box figure 1.5 m tall: legs to 0.8 m, then a hip block 0.36 m wide, a waist block
    /// 0.26 m and a chest block 0.32 m (all 0.2 m deep), arms apart from the torso up to
    /// 1.3 m and joined to it above.
    #[test]
    fn box_figure_measurements() {
        let (mut p, mut t) = (Vec::new(), Vec::new());
        let b = |x0: f64, y0: f64, x1: f64, y1: f64| (DVec3::new(x0, y0, -0.1), DVec3::new(x1, y1, 0.1));
        for (min, max) in [
            b(-0.15, 0.0, -0.05, 0.82), b(0.05, 0.0, 0.15, 0.82), // legs, overlapping the hip block
            b(-0.18, 0.8, 0.18, 1.0), b(-0.13, 1.0, 0.13, 1.15), b(-0.16, 1.15, 0.16, 1.5), // torso
            b(0.2, 0.9, 0.25, 1.3), b(-0.25, 0.9, -0.2, 1.3), // arms
            b(0.1, 1.3, 0.25, 1.4), b(-0.25, 1.3, -0.1, 1.4), // shoulders joining arms and torso
        ] {
            add_box(&mut p, &mut t, min, max);
        }
        let bones = [
            bone("pelvis", 0.9), bone("spine_01", 1.0), bone("spine_02", 1.07), bone("spine_03", 1.2), bone("neck_01", 1.45),
            bone("calf_l", 0.4), bone("calf_r", 0.4), bone("upperarm_l", 1.42), bone("upperarm_r", 1.42),
        ];
        let m = measure_body(&p, &t, &bones).unwrap();
        assert!((m.height - 1.5).abs() < 1e-12);
        assert!((m.hip - 2.0 * (0.36 + 0.2)).abs() < 1e-9, "hip {}", m.hip);
        assert!((m.waist - 2.0 * (0.26 + 0.2)).abs() < 1e-9, "waist {}", m.waist);
        assert!((m.bust - 2.0 * (0.32 + 0.2)).abs() < 1e-9, "bust {}", m.bust);
        assert!((m.crotch_level - 0.8).abs() <= 1.5 * LEVEL_STEP, "crotch {}", m.crotch_level);
        assert!((m.armpit_level - 1.3).abs() <= 1.5 * LEVEL_STEP, "armpit {}", m.armpit_level);
        assert!(measure_body(&p, &t, &bones[..4]).is_err(), "missing joints are an error");
    }

    #[test]
    fn spine_point_interpolates_and_clamps() {
        let axis = [DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 2.0, -1.0)];
        assert_eq!(spine_point(&axis, 0.0), DVec2::new(0.0, 0.0));
        assert_eq!(spine_point(&axis, 1.5), DVec2::new(0.0, -0.5));
        assert_eq!(spine_point(&axis, 9.0), DVec2::new(0.0, -1.0));
    }
}
