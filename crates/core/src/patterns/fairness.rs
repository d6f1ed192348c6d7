//! Fair outlines (#24): whether a graded pattern's outline keeps the shape language of its
//! source pattern. L² stretch and seam lengths do not see a straight side seam turned into an
//! S-curve; these measures do.
//!
//! A panel's boundary loop is cut into runs at its corners: vertices where the *source*
//! outline turns by more than [`CORNER_DEGREES`]. For each run of at least [`MIN_RUN`]
//! vertices, on the source pattern and on the graded one:
//! - straightness: the largest distance of the run's points from the chord between its ends;
//! - wiggle: the run resampled every [`SAMPLE_SPACING`] of arc length, θ the direction of each
//!   sample segment, wiggle = Σ|Δθ| − |ΣΔθ| (0 for a straight line or a curve that turns one
//!   way; a bulge and a dent add twice their turn).
//!
//! A graded run is fair when its wiggle is at most [`WIGGLE_ALLOWANCE_DEGREES`] above its
//! source run's, and, when the source run is straight (within [`STRAIGHT`] of its chord), it
//! stays within [`STRAIGHT_ALLOWANCE`] of its own.
//!
//! The same runs in 3D (the seam or hem curve on the garment, where the ripples that the
//! flattening writes into the outline would start): [`turning_deg_3d`], the total turn Σ|Δθ|
//! of the curve resampled every [`SAMPLE_SPACING`]; a space curve has no signed turn, so the
//! graded curve is compared with its source curve by their total turns ([`OutlineRun3d`]): a
//! smooth curve carried onto another body keeps its total turn up to its change of shape,
//! ripples add twice their turn.

use glam::{DVec2, DVec3, Vec2, Vec3};

use crate::mesh::{topology, TriMesh};

/// The source outline turns by more than this at a corner (degrees).
pub const CORNER_DEGREES: f64 = 25.0;
/// Runs shorter than this (vertices) are not measured.
pub const MIN_RUN: usize = 5;
/// Arc length between the samples of the wiggle (metres).
pub const SAMPLE_SPACING: f64 = 0.02;
/// A source run this close to its chord is straight (metres) …
pub const STRAIGHT: f64 = 0.0005;
/// … and its graded run must stay this close to its own (metres).
pub const STRAIGHT_ALLOWANCE: f64 = 0.0015;
/// A graded run may wiggle this much more than its source run (degrees).
pub const WIGGLE_ALLOWANCE_DEGREES: f64 = 10.0;

/// One run of a panel's outline, measured on the source and on the graded pattern.
#[derive(Clone, Debug, PartialEq)]
pub struct OutlineRun {
    /// Its vertices in order along the loop (indices into the panel's pattern).
    pub vertices: Vec<u32>,
    /// Arc length on the source pattern, metres.
    pub length: f64,
    pub source_wiggle_deg: f64,
    pub wiggle_deg: f64,
    pub source_straightness: f64,
    pub straightness: f64,
}

impl OutlineRun {
    /// Wiggles more than its source run allows.
    pub fn wiggly(&self) -> bool {
        self.wiggle_deg > self.source_wiggle_deg + WIGGLE_ALLOWANCE_DEGREES
    }

    /// A straight source run that bent.
    pub fn bent(&self) -> bool {
        self.source_straightness <= STRAIGHT && self.straightness > STRAIGHT_ALLOWANCE
    }
}

/// The signed turn from direction `a` to `b`, radians in (−π, π].
fn turn(a: DVec2, b: DVec2) -> f64 {
    a.perp_dot(b).atan2(a.dot(b))
}

/// Whether an outline turns at `here` (between prev → here and here → next) by more than
/// [`CORNER_DEGREES`]; false where an edge has no length.
pub fn is_corner(prev: DVec2, here: DVec2, next: DVec2) -> bool {
    match ((here - prev).try_normalize(), (next - here).try_normalize()) {
        (Some(a), Some(b)) => turn(a, b).abs().to_degrees() > CORNER_DEGREES,
        _ => false,
    }
}

/// Σ|Δθ| − |ΣΔθ| of a polyline resampled every `spacing` of arc length, degrees.
pub fn wiggle_deg(points: &[DVec2], spacing: f64) -> f64 {
    let samples = resample(points, spacing);
    let directions: Vec<DVec2> = samples.windows(2).filter_map(|w| (w[1] - w[0]).try_normalize()).collect();
    let turns: Vec<f64> = directions.windows(2).map(|w| turn(w[0], w[1])).collect();
    (turns.iter().map(|t| t.abs()).sum::<f64>() - turns.iter().sum::<f64>().abs()).to_degrees()
}

/// Points every `spacing` of arc length along a polyline, its two ends included (the last
/// sample interval may be shorter).
fn resample(points: &[DVec2], spacing: f64) -> Vec<DVec2> {
    resample_by(points, spacing, DVec2::distance, DVec2::lerp)
}

/// [`resample`] for points of any dimension, given their distance and interpolation.
fn resample_by<P: Copy + PartialEq>(points: &[P], spacing: f64, distance: impl Fn(P, P) -> f64, lerp: impl Fn(P, P, f64) -> P) -> Vec<P> {
    let mut out = vec![points[0]];
    let mut carried = 0.0;
    for w in points.windows(2) {
        let (a, b) = (w[0], w[1]);
        let length = distance(a, b);
        let mut at = spacing - carried;
        while at < length {
            out.push(lerp(a, b, at / length));
            at += spacing;
        }
        carried = length - (at - spacing);
    }
    if out.last() != points.last() {
        out.push(*points.last().expect("points"));
    }
    out
}

/// The total turn Σ|Δθ| of a space curve resampled every `spacing` of arc length, degrees.
pub fn turning_deg_3d(points: &[DVec3], spacing: f64) -> f64 {
    let samples = resample_by(points, spacing, DVec3::distance, DVec3::lerp);
    let directions: Vec<DVec3> = samples.windows(2).filter_map(|w| (w[1] - w[0]).try_normalize()).collect();
    directions.windows(2).map(|w| w[0].cross(w[1]).length().atan2(w[0].dot(w[1]))).sum::<f64>().to_degrees()
}

/// One outline run's curve on the garment in 3D, source and graded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutlineRun3d {
    pub source_turn_deg: f64,
    pub turn_deg: f64,
}

impl OutlineRun3d {
    /// The 3D curves of `run` (its vertices mapped to the garment's by `vertex`), on the
    /// `source` and `graded` garments (metres).
    pub fn of(run: &OutlineRun, vertex: impl Fn(u32) -> usize, source: &[Vec3], graded: &[Vec3]) -> OutlineRun3d {
        let curve = |p: &[Vec3]| run.vertices.iter().map(|&v| p[vertex(v)].as_dvec3()).collect::<Vec<DVec3>>();
        OutlineRun3d { source_turn_deg: turning_deg_3d(&curve(source), SAMPLE_SPACING), turn_deg: turning_deg_3d(&curve(graded), SAMPLE_SPACING) }
    }

    /// Turns more than its source curve by more than [`WIGGLE_ALLOWANCE_DEGREES`]: ripples.
    pub fn wiggly(&self) -> bool {
        self.turn_deg > self.source_turn_deg + WIGGLE_ALLOWANCE_DEGREES
    }
}

/// The largest distance of the points from the chord between the first and the last.
pub fn straightness(points: &[DVec2]) -> f64 {
    let (a, b) = (points[0], *points.last().expect("points"));
    let Some(direction) = (b - a).try_normalize() else {
        return points.iter().map(|p| p.distance(a)).fold(0.0, f64::max);
    };
    points.iter().map(|p| (*p - a).perp_dot(direction).abs()).fold(0.0, f64::max)
}

/// The runs of a panel's outline (module header): `triangles` local to the panel, `source`
/// and `graded` its patterns (metres). Loops without corners are one run around.
pub fn outline_runs(triangles: &[[u32; 3]], source: &[Vec2], graded: &[Vec2]) -> Vec<OutlineRun> {
    let positions = source.iter().map(|p| p.extend(0.0)).collect();
    let loops = topology(&TriMesh::new(positions, triangles.to_vec())).boundary_loops;
    let s: Vec<DVec2> = source.iter().map(|p| p.as_dvec2()).collect();
    let g: Vec<DVec2> = graded.iter().map(|p| p.as_dvec2()).collect();
    let mut runs = Vec::new();
    for l in loops.iter().filter(|l| l.len() >= 3) {
        let n = l.len();
        let corner: Vec<bool> = (0..n).map(|k| is_corner(s[l[(k + n - 1) % n] as usize], s[l[k] as usize], s[l[(k + 1) % n] as usize])).collect();
        let corners: Vec<usize> = (0..n).filter(|&k| corner[k]).collect();
        let spans: Vec<(usize, usize)> = match corners.as_slice() {
            [] => vec![(0, n)],
            cs => (0..cs.len()).map(|i| (cs[i], (cs[(i + 1) % cs.len()] + n - cs[i] - 1) % n + 1)).collect(),
        };
        for (start, steps) in spans {
            let vertices: Vec<u32> = (0..=steps).map(|k| l[(start + k) % n]).collect();
            if vertices.len() < MIN_RUN {
                continue;
            }
            let (sp, gp): (Vec<DVec2>, Vec<DVec2>) = vertices.iter().map(|&v| (s[v as usize], g[v as usize])).unzip();
            runs.push(OutlineRun {
                length: sp.windows(2).map(|w| w[0].distance(w[1])).sum(),
                source_wiggle_deg: wiggle_deg(&sp, SAMPLE_SPACING),
                wiggle_deg: wiggle_deg(&gp, SAMPLE_SPACING),
                source_straightness: straightness(&sp),
                straightness: straightness(&gp),
                vertices,
            });
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 0.6 × 0.4 m rectangle of 12 × 8 quads, its pattern at `f(x, y)`.
    fn rectangle(f: impl Fn(f32, f32) -> Vec2) -> (Vec<[u32; 3]>, Vec<Vec2>, Vec<Vec2>) {
        let (nx, ny) = (12u32, 8u32);
        let mut source = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                source.push(Vec2::new(0.6 * i as f32 / nx as f32, 0.4 * j as f32 / ny as f32));
            }
        }
        let at = |i: u32, j: u32| j * (nx + 1) + i;
        let mut triangles = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        let graded = source.iter().map(|p| f(p.x, p.y)).collect();
        (triangles, source, graded)
    }

    #[test]
    fn a_scaled_rectangle_keeps_four_straight_runs_and_a_wavy_side_is_caught() {
        let (t, s, g) = rectangle(|x, y| Vec2::new(1.1 * x, 0.9 * y));
        let runs = outline_runs(&t, &s, &g);
        assert_eq!(runs.len(), 4, "four sides between four corners");
        assert!(runs.iter().all(|r| r.wiggle_deg < 1e-6 && r.straightness < 1e-6 && !r.wiggly() && !r.bent()), "{runs:?}");
        // One long side made an S: y += 8 mm · sin(2π x / 0.6) along the bottom.
        let (t, s, g) = rectangle(|x, y| Vec2::new(x, y + if y == 0.0 { 0.008 * (std::f32::consts::TAU * x / 0.6).sin() } else { 0.0 }));
        let runs = outline_runs(&t, &s, &g);
        let bottom = runs.iter().find(|r| r.vertices.len() == 13 && r.source_straightness < 1e-9 && r.straightness > 0.003).expect("the bottom side");
        assert!(bottom.bent() && bottom.wiggly(), "{bottom:?}");
        assert_eq!(runs.iter().filter(|r| r.bent()).count(), 1);
    }

    #[test]
    fn a_curve_that_turns_one_way_does_not_wiggle() {
        let arc: Vec<DVec2> = (0..=40).map(|k| DVec2::from_angle(k as f64 / 40.0 * 2.0) * 0.5).collect();
        assert!(wiggle_deg(&arc, SAMPLE_SPACING) < 1e-6);
        let zigzag: Vec<DVec2> = (0..=40).map(|k| DVec2::new(k as f64 * 0.02, if k % 2 == 0 { 0.0 } else { 0.005 })).collect();
        assert!(wiggle_deg(&zigzag, SAMPLE_SPACING) > 500.0);
    }

    /// In 3D: a circle of any radius turns 360° (a half circle 180°), however it lies; a
    /// straight line 0°; ripples across the line add their turn.
    #[test]
    fn a_space_curve_turns_by_its_shape_and_its_ripples() {
        let tilt = glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        for radius in [0.2, 0.5] {
            let circle: Vec<DVec3> = (0..=400).map(|k| tilt * DVec2::from_angle(k as f64 / 400.0 * std::f64::consts::TAU).extend(0.0) * radius).collect();
            // An open polyline misses the turn at its ends: one sample's turn, 360° · spacing / length.
            let step = 360.0 * SAMPLE_SPACING / (std::f64::consts::TAU * radius);
            assert!((turning_deg_3d(&circle, SAMPLE_SPACING) - 360.0).abs() < step + 1.0, "{}", turning_deg_3d(&circle, SAMPLE_SPACING));
            let half = &circle[..=200];
            assert!((turning_deg_3d(half, SAMPLE_SPACING) - 180.0).abs() < step + 1.0);
        }
        let line: Vec<DVec3> = (0..=50).map(|k| DVec3::new(0.01 * k as f64, 0.0, 0.0)).collect();
        assert!(turning_deg_3d(&line, SAMPLE_SPACING) < 1e-6);
        let rippled: Vec<DVec3> = line.iter().map(|p| *p + DVec3::Z * 0.004 * (p.x * std::f64::consts::TAU / 0.1).sin()).collect();
        assert!(turning_deg_3d(&rippled, SAMPLE_SPACING) > 100.0, "{}", turning_deg_3d(&rippled, SAMPLE_SPACING));
        let run = OutlineRun { vertices: (0..=50).collect(), length: 0.5, source_wiggle_deg: 0.0, wiggle_deg: 0.0, source_straightness: 0.0, straightness: 0.0 };
        let (source, graded): (Vec<Vec3>, Vec<Vec3>) = line.iter().zip(&rippled).map(|(a, b)| (a.as_vec3(), b.as_vec3())).unzip();
        let measured = OutlineRun3d::of(&run, |v| v as usize, &source, &graded);
        assert!(measured.wiggly() && !OutlineRun3d::of(&run, |v| v as usize, &source, &source).wiggly());
    }
}
