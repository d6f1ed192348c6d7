//! Pattern flattening (paper §5.5): developable panels flatten exactly, curved ones with the
//! expected distortion trend, seams keep matching lengths, identity gives the source back.

use std::f64::consts::PI;

use glam::{DVec2, DVec3, Vec2, Vec3};
use regrade_core::patterns::arap::{refine_arap, ArapOptions};
use regrade_core::patterns::least_stretch::{refine_least_stretch, LeastStretchOptions};
use regrade_core::patterns::lscm::flatten_lscm;
use regrade_core::patterns::stretch::l2_stretch;
use regrade_core::patterns::{grade_patterns, grade_patterns_from_source, GradeOptions, PatternRest, PatternStart};

/// A grid of (rows+1)×(cols+1) vertices mapped by `f(u, v)`, u, v ∈ [0, 1].
fn grid(rows: usize, cols: usize, f: impl Fn(f64, f64) -> DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut positions = Vec::new();
    for i in 0..=rows {
        for j in 0..=cols {
            positions.push(f(j as f64 / cols as f64, i as f64 / rows as f64));
        }
    }
    let at = |i: usize, j: usize| (i * (cols + 1) + j) as u32;
    let mut triangles = Vec::new();
    for i in 0..rows {
        for j in 0..cols {
            triangles.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    (positions, triangles)
}

fn flatten(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec2> {
    let start = flatten_lscm(positions, triangles, 0).unwrap();
    refine_arap(positions, triangles, &start, &[], &ArapOptions::default(), 0).unwrap().uv
}

#[test]
fn a_cylinder_cut_open_flattens_to_its_exact_rectangle() {
    // Radius 0.15 m, height 0.6 m, 300° of arc: a skirt panel.
    let (radius, height, arc) = (0.15, 0.6, 300f64.to_radians());
    let (p, t) = grid(24, 60, |u, v| DVec3::new(radius * (u * arc).cos(), v * height, radius * (u * arc).sin()));
    let uv = flatten(&p, &t);
    let s = l2_stretch(&uv, &p, &t);
    assert!(s.l2_normalised <= 1.0001, "{s:?}");
    // The chordal mesh of the cylinder is itself developable: its true width is the chord sum.
    let chord = 60.0 * 2.0 * radius * (arc / 120.0).sin();
    let width = uv[60].distance(uv[0]);
    let side = uv[24 * 61].distance(uv[0]);
    assert!((width - chord).abs() < 1e-5, "width {width} vs {chord}");
    assert!((side - height).abs() < 1e-5, "height {side}");
    assert!((s.area_ratio - 1.0).abs() < 1e-5);
    assert_eq!(s.flipped, 0);
}

#[test]
fn a_cone_frustum_flattens_without_stretch() {
    // An A-line skirt panel: radius 0.12 → 0.3 m over 0.55 m, 170° of arc.
    let arc = 170f64.to_radians();
    let (p, t) = grid(20, 40, |u, v| {
        let r = 0.12 + 0.18 * v;
        DVec3::new(r * (u * arc).cos(), -0.55 * v, r * (u * arc).sin())
    });
    let s = l2_stretch(&flatten(&p, &t), &p, &t);
    assert!(s.l2_normalised <= 1.0001, "{s:?}");
    assert!((s.area_ratio - 1.0).abs() < 1e-4, "{s:?}");
}

#[test]
fn sphere_caps_distort_more_as_they_grow() {
    let stretch_of_cap = |half_angle: f64| {
        let (p, t) = grid(16, 32, |u, v| {
            let (theta, phi) = (v * half_angle, u * 2.0 * PI);
            DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
        });
        // The pole row collapses to one point: drop its degenerate triangles by welding.
        let (p, t) = weld_pole(p, t, 33);
        l2_stretch(&flatten(&p, &t), &p, &t).l2_normalised
    };
    let small = stretch_of_cap(0.3);
    let medium = stretch_of_cap(0.6);
    let large = stretch_of_cap(1.0);
    assert!(small > 1.0 && small < medium && medium < large, "{small} {medium} {large}");
    // The excess stretch grows much faster than the cap (≈ the fourth power of its angle):
    // measured 7.0e-6 for a 17° cap and 8.8e-4 for a 57° one, a ratio of 126 where
    // (1.0 / 0.3)⁴ = 123.
    assert!(small < 1.0001 && large > 1.0005, "{small} {large}");
    let ratio = (large - 1.0) / (small - 1.0);
    assert!(ratio > 60.0 && ratio < 250.0, "excess ratio {ratio}");
}

/// Merges the first `count` vertices (the pole row) into vertex 0 and drops the
/// triangles that collapse.
fn weld_pole(p: Vec<DVec3>, t: Vec<[u32; 3]>, count: u32) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let map = |v: u32| if v < count { 0 } else { v - count + 1 };
    let positions = std::iter::once(p[0]).chain(p[count as usize..].iter().copied()).collect();
    let triangles = t.into_iter().map(|tri| tri.map(map)).filter(|tri| tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2]).collect();
    (positions, triangles)
}

/// A tube split into a front and a back panel along two side seams (split mesh + weld map).
fn two_panel_tube(radius_x: f64, radius_z: f64) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<u32>) {
    tube_with_radius(&|angle, _| (radius_x * angle.cos(), radius_z * angle.sin()))
}

/// The same two-panel tube with the cross-section point of each (angle, height) given.
fn tube_with_radius(section: &dyn Fn(f64, f64) -> (f64, f64)) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<u32>) {
    tube(12, 24, section)
}

/// A two-panel tube 0.5 m tall of `rows` × `cols` quads per panel, welded at its two side
/// seams (angles 0 and π).
fn tube(rows: usize, cols: usize, section: &dyn Fn(f64, f64) -> (f64, f64)) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<u32>) {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut weld = Vec::new();
    for panel in 0..2u32 {
        let base = positions.len() as u32;
        for i in 0..=rows {
            for j in 0..=cols {
                let angle = PI * (panel as f64 + j as f64 / cols as f64);
                let y = -0.5 * i as f64 / rows as f64;
                let (x, z) = section(angle, y);
                positions.push(Vec3::new(x as f32, y as f32, z as f32));
                // Welded id: the ring position modulo the full turn.
                let ring = (panel as usize * cols + j) % (2 * cols);
                weld.push((i * 2 * cols + ring) as u32);
            }
        }
        let at = |i: usize, j: usize| base + (i * (cols + 1) + j) as u32;
        for i in 0..rows {
            for j in 0..cols {
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            }
        }
    }
    (positions, triangles, weld)
}

#[test]
fn graded_tube_panels_have_matching_side_seams_and_keep_their_source_shape_under_identity() {
    let (source, triangles, weld) = two_panel_tube(0.16, 0.11);
    let lscm = grade_patterns(&source, &triangles, &weld, None, &GradeOptions { start: PatternStart::Lscm, ..Default::default() }).unwrap();
    assert_eq!(lscm.panels.len(), 2);
    assert_eq!(lscm.seams.len(), 2, "two side seams");
    for seam in &lscm.seams {
        assert_eq!(seam.panels, (0, 1));
        assert!(seam.mismatch < 1e-4, "{seam:?}");
        assert!((seam.lengths.0 - 0.5).abs() < 1e-4);
    }
    for panel in &lscm.panels {
        assert!(panel.stretch.l2_normalised < 1.0001);
    }
    // Identity: grading the garment against its own patterns returns them (0.1 mm).
    let source_uv: Vec<Vec2> = lscm.uv.clone();
    let again = grade_patterns(&source, &triangles, &weld, Some(&source_uv), &GradeOptions::default()).unwrap();
    let worst = again.uv.iter().zip(&source_uv).map(|(a, b)| a.distance(*b)).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "identity moved a pattern point by {worst} m");
    // A wider graded tube: its patterns grow and stay aligned (same centre and orientation).
    let (wider, _, _) = two_panel_tube(0.19, 0.13);
    let graded = grade_patterns(&wider, &triangles, &weld, Some(&source_uv), &GradeOptions::default()).unwrap();
    for panel in &graded.panels {
        assert!(panel.area > panel.source_area.unwrap() * 1.1);
        assert!(panel.stretch.l2_normalised < 1.0001);
    }
}

/// Source patterns that are not an isometry of their 3D garment (here 2 % of ease along
/// the pattern's x) are graded relative to themselves: the identity gives them back, and a
/// tube 20 % wider gets patterns that keep the 2 % of ease over its own 3D area; the seams
/// still sew. Flattening the graded 3D garment alone (`PatternRest::Garment`) drops it.
#[test]
fn patterns_graded_relative_to_the_source_keep_its_ease() {
    let (source, triangles, weld) = two_panel_tube(0.16, 0.11);
    let flat = grade_patterns(&source, &triangles, &weld, None, &GradeOptions { start: PatternStart::Lscm, ..Default::default() }).unwrap();
    let eased: Vec<Vec2> = flat.uv.iter().map(|p| Vec2::new(1.02 * p.x, p.y)).collect();
    let identity = grade_patterns_from_source(&source, &triangles, &weld, Some(&eased), Some(&source), &GradeOptions::default()).unwrap();
    let worst = identity.uv.iter().zip(&eased).map(|(a, b)| a.distance(*b)).fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "identity moved a pattern point by {worst} m");
    let isometric = grade_patterns_from_source(&source, &triangles, &weld, Some(&eased), Some(&source), &GradeOptions { rest: PatternRest::Garment, ..Default::default() }).unwrap();
    for panel in &isometric.panels {
        assert!((panel.stretch.area_ratio - 1.0).abs() < 0.002, "the 3D garment alone: area ratio {}", panel.stretch.area_ratio);
    }
    let (wider, _, _) = two_panel_tube(0.192, 0.132);
    let graded = grade_patterns_from_source(&wider, &triangles, &weld, Some(&eased), Some(&source), &GradeOptions::default()).unwrap();
    for panel in &graded.panels {
        assert!((panel.stretch.area_ratio - 1.02).abs() < 0.003, "ease not kept: area ratio {}", panel.stretch.area_ratio);
        assert!(panel.area > panel.source_area.unwrap() * 1.15);
    }
    for seam in &graded.seams {
        assert!(seam.mismatch < 1e-4, "{seam:?}");
    }
    assert!(graded.panels.iter().all(|p| p.relative_to_source));
    // Texture coordinates that are no sewing pattern (an atlas at 0.3 of true scale, as
    // other tools write them) do not set the scale: those panels are flattened from the 3D.
    let atlas: Vec<Vec2> = eased.iter().map(|p| 0.3 * *p).collect();
    let from_atlas = grade_patterns_from_source(&wider, &triangles, &weld, Some(&atlas), Some(&source), &GradeOptions::default()).unwrap();
    for panel in &from_atlas.panels {
        assert!(!panel.relative_to_source);
        assert!((panel.stretch.area_ratio - 1.0).abs() < 0.002, "area ratio {}", panel.stretch.area_ratio);
    }
}

/// The cross-section of a tube whose front (around angle π/2) bulges out by up to 35 %
/// halfway down: doubly curved there, a plain cylinder at the back.
fn bulging_front(angle: f64, y: f64) -> (f64, f64) {
    let front = (-(angle - PI / 2.0).powi(2) / 0.3).exp() * (PI * -y / 0.5).sin();
    let r = 0.15 * (1.0 + 0.35 * front);
    (r * angle.cos(), r * angle.sin())
}

#[test]
fn seam_edges_keep_their_3d_length_so_a_curved_panel_still_matches_its_neighbour() {
    // The front panel bulges (doubly curved, not developable); the back is a plain cylinder.
    let (positions, triangles, weld) = tube_with_radius(&bulging_front);
    let free = GradeOptions { start: PatternStart::Lscm, arap: ArapOptions { held_edge_weight: 0.0, ..Default::default() }, ..Default::default() };
    let held = GradeOptions { start: PatternStart::Lscm, ..Default::default() };
    let worst = |options: &GradeOptions| {
        let graded = grade_patterns(&positions, &triangles, &weld, None, options).unwrap();
        let mismatch = graded.seams.iter().map(|s| s.mismatch).fold(0.0, f64::max);
        let stretch = graded.panels.iter().map(|p| p.stretch.l2_normalised).fold(1.0, f64::max);
        (mismatch, stretch)
    };
    let (free_mismatch, free_stretch) = worst(&free);
    let (held_mismatch, held_stretch) = worst(&held);
    // Without the held edges the bulging panel's seams come out shorter than the back's.
    assert!(free_mismatch > 1e-3, "free flattening mismatch {free_mismatch} m: the test would not see a regression");
    assert!(held_mismatch < 2e-4, "held edges mismatch {held_mismatch} m");
    // …at a small cost in stretch (measured: 1.0018 against 1.0013 free, mismatch 18 mm → 0.09 mm).
    assert!(held_stretch < free_stretch + 0.002, "{held_stretch} vs {free_stretch}");
}

/// Every held edge as its own run.
fn each_edge(held: &[([u32; 2], f64)]) -> Vec<(Vec<[u32; 2]>, f64)> {
    held.iter().map(|&(e, l)| (vec![e], l)).collect()
}

/// The boundary edges of a panel with their 3D lengths (what a seam holds).
fn boundary_lengths(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<([u32; 2], f64)> {
    let mut count = std::collections::BTreeMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    count.into_iter().filter(|&(_, c)| c == 1).map(|((a, b), _)| ([a, b], positions[a as usize].distance(positions[b as usize]))).collect()
}

#[test]
fn least_stretch_straightens_a_distorted_developable_panel() {
    // The cylinder skirt panel of the first test, its exact flattening sheared and bent by
    // up to 6 % (no triangle flipped): the refinement finds the isometry again.
    let (radius, height, arc) = (0.15, 0.6, 300f64.to_radians());
    let (p, t) = grid(24, 60, |u, v| DVec3::new(radius * (u * arc).cos(), v * height, radius * (u * arc).sin()));
    let exact = flatten(&p, &t);
    let distorted: Vec<DVec2> = exact.iter().map(|q| DVec2::new(q.x * (1.0 + 0.06 * (q.y / height * PI).sin()) + 0.03 * q.y, q.y)).collect();
    let before = l2_stretch(&distorted, &p, &t);
    assert!(before.l2_normalised > 1.001 && before.flipped == 0, "the start must be visibly distorted: {before:?}");
    let held = boundary_lengths(&p, &t);
    let result = refine_least_stretch(&p, &t, &distorted, &each_edge(&held), &LeastStretchOptions::default(), 0).unwrap().expect("unflipped start");
    let after = l2_stretch(&result.uv, &p, &t);
    assert!(after.l2_normalised <= 1.0001, "{after:?}");
    assert_eq!(after.flipped, 0);
    assert!(result.energy_history.windows(2).all(|w| w[1] <= w[0]), "the objective rose");
    let worst_edge = held.iter().map(|&([i, j], l)| (result.uv[i as usize].distance(result.uv[j as usize]) - l).abs()).fold(0.0, f64::max);
    assert!(worst_edge < 1e-4, "a boundary edge is off its length by {worst_edge} m");
}

#[test]
fn least_stretch_lowers_what_arap_leaves_on_a_doubly_curved_panel() {
    // A 40° sphere cap of radius 0.3 m (a bust or a belly): not developable, so some stretch
    // stays, but less than ARAP's, with no triangle flipped, the rim kept at its length and
    // the pattern's area kept at ARAP's (L² alone is scale-free and would shrink it).
    let (p, t) = grid(16, 32, |u, v| {
        let (theta, phi) = (v * 0.7, u * 2.0 * PI);
        DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()) * 0.3
    });
    let (p, t) = weld_pole(p, t, 33);
    let held = boundary_lengths(&p, &t);
    let start = flatten_lscm(&p, &t, 0).unwrap();
    let arap = refine_arap(&p, &t, &start, &held.iter().map(|h| h.0).collect::<Vec<_>>(), &ArapOptions::default(), 0).unwrap().uv;
    let arap_stretch = l2_stretch(&arap, &p, &t);
    let result = refine_least_stretch(&p, &t, &arap, &each_edge(&held), &LeastStretchOptions::default(), 0).unwrap().expect("unflipped start");
    let least = l2_stretch(&result.uv, &p, &t);
    // Measured: ARAP 1.000435 at its minimum, least stretch 1.000411.
    assert!(least.l2_normalised < arap_stretch.l2_normalised - 0.00001, "{least:?} vs ARAP {arap_stretch:?}");
    assert!((least.area_ratio - arap_stretch.area_ratio).abs() < 0.001, "{least:?} vs ARAP {arap_stretch:?}");
    assert_eq!(least.flipped, 0);
    let rim: f64 = held.iter().map(|h| h.1).sum();
    let flat_rim: f64 = held.iter().map(|&([i, j], _)| result.uv[i as usize].distance(result.uv[j as usize])).sum();
    assert!((flat_rim - rim).abs() < 2e-4, "rim {flat_rim} m against {rim} m");
}

#[test]
fn only_panels_above_the_stretch_limit_are_refined_for_least_stretch() {
    // The bulging front of the two-panel tube (L² about 1.0018 after ARAP with held seams).
    let (positions, triangles, weld) = tube_with_radius(&bulging_front);
    let with_limit = |limit: f64| {
        let options = GradeOptions { start: PatternStart::Lscm, stretch_limit: limit, ..Default::default() };
        grade_patterns(&positions, &triangles, &weld, None, &options).unwrap()
    };
    let (never, default, always) = (with_limit(f64::INFINITY), with_limit(GradeOptions::default().stretch_limit), with_limit(1.0));
    let worst = |g: &regrade_core::patterns::GradedPatterns| g.panels.iter().map(|p| p.stretch.l2_normalised).fold(1.0, f64::max);
    assert!(worst(&never) > 1.001 && worst(&never) < 1.003, "the test panel moved: {}", worst(&never));
    // Below the limit nothing changes…
    assert_eq!(default.uv, never.uv);
    assert!(default.panels.iter().all(|p| p.least_stretch_iterations.is_none()));
    // …above it the refinement runs, stretches less and still sews (0.2 mm).
    assert!(always.panels.iter().any(|p| p.least_stretch_iterations.is_some()));
    // Measured: 1.00175 → 1.00157.
    assert!(worst(&always) < worst(&never) - 0.0001, "{} vs {}", worst(&always), worst(&never));
    assert!(always.seams.iter().all(|s| s.mismatch < 2e-4), "{:?}", always.seams);
}

#[test]
fn holding_boundary_runs_instead_of_edges_stretches_less_and_still_sews() {
    // The bulging front again, refined for least stretch on every panel: holding each
    // boundary edge at its length pins the rim, holding 20 cm runs lets the stretch spread
    // along it while the two sides of each seam keep the same length piece by piece.
    let (positions, triangles, weld) = tube_with_radius(&bulging_front);
    let graded = |run: f64| {
        let options = GradeOptions { start: PatternStart::Lscm, stretch_limit: 1.0, held_run_length: run, ..Default::default() };
        grade_patterns(&positions, &triangles, &weld, None, &options).unwrap()
    };
    let (edges, runs) = (graded(0.0), graded(0.2));
    let worst = |g: &regrade_core::patterns::GradedPatterns| g.panels.iter().map(|p| p.stretch.l2_normalised).fold(1.0, f64::max);
    // Measured: 1.00157 (edges) → 1.00137 (runs).
    assert!(worst(&runs) < worst(&edges) - 0.0001, "{} vs {}", worst(&runs), worst(&edges));
    assert!(runs.seams.iter().all(|s| s.mismatch < 2e-4), "{:?}", runs.seams);
    // Piece by piece: at the cuts (the seam's 3D length in thirds: 0.5 m in 0.2 m pieces)
    // the two sides have the same length from the seam's start; within a piece they may
    // differ a little (the tube's welded ids grow down the seam, so its edge pairs come in
    // order along it).
    let uv = |v: u32| runs.uv[v as usize].as_dvec2();
    let p3 = |v: u32| positions[v as usize].as_dvec3();
    for seam in &runs.seams {
        let total: f64 = seam.edges.iter().map(|(e, _)| p3(e[0]).distance(p3(e[1]))).sum();
        let (mut a, mut b, mut walked) = (0.0, 0.0, 0.0);
        let (mut at_cuts, mut within) = (0.0f64, 0.0f64);
        for (e, f) in &seam.edges {
            a += uv(e[0]).distance(uv(e[1]));
            b += uv(f[0]).distance(uv(f[1]));
            walked += p3(e[0]).distance(p3(e[1]));
            within = within.max((a - b).abs());
            if [1.0, 2.0].iter().any(|k| (walked - k * total / 3.0).abs() < 1e-3 * total) {
                at_cuts = at_cuts.max((a - b).abs());
            }
        }
        // Measured: 0.005 mm at the cuts, 2.9 mm within a piece.
        assert!(at_cuts < 1e-4, "seam {}: the sides differ by {at_cuts} m at a cut", seam.id);
        assert!(within < 5e-3, "seam {}: the sides drift apart by {within} m", seam.id);
        assert!((seam.drift - within).abs() < 1e-12, "the seam's own drift {} against {within}", seam.drift);
    }
    // Hems keep their length too (one run each, the whole hem).
    let hem = |g: &regrade_core::patterns::GradedPatterns| g.panels.iter().map(|p| p.perimeter).sum::<f64>();
    assert!((hem(&runs) - hem(&edges)).abs() < 1e-3, "perimeters {} vs {}", hem(&runs), hem(&edges));
}

/// A tube (r = 16 cm) and its patterns, and the tube graded onto one of 17 cm whose side
/// seams ripple along the surface by `amplitude` radians in 12.5 cm waves, the fabric next to
/// them sheared along.
struct RippledTube {
    source: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    weld: Vec<u32>,
    source_uv: Vec<Vec2>,
    graded_3d: Vec<Vec3>,
}

fn rippled_tube(amplitude: f64) -> RippledTube {
    let (rows, cols) = (48, 24);
    let (source, triangles, weld) = tube(rows, cols, &|angle, _| (0.16 * angle.cos(), 0.16 * angle.sin()));
    let flat = grade_patterns(&source, &triangles, &weld, None, &GradeOptions { start: PatternStart::Lscm, ..Default::default() }).unwrap();
    let rippled = |angle: f64, y: f64| {
        let to_seam = (angle % PI).min(PI - angle % PI);
        let shifted = angle + amplitude * (2.0 * PI * y / 0.125).sin() * (-to_seam.powi(2) / 0.02).exp();
        (0.17 * shifted.cos(), 0.17 * shifted.sin())
    };
    let (graded_3d, _, _) = tube(rows, cols, &rippled);
    RippledTube { source, triangles, weld, source_uv: flat.uv, graded_3d }
}

/// Grading keeps the outline fair (the bends of `ArapOptions::bend_weight`): a tube graded
/// onto one whose side seams ripple along the surface (±6 mm, 12.5 cm waves, the fabric next to
/// them sheared along) gets straight side seams in its patterns, its source's, within a few
/// degrees of wiggle where the flattening without bends copies the ripple; the seams still sew
/// and the stretch stays low.
#[test]
fn a_rippled_seam_grades_to_a_fair_outline() {
    use regrade_core::patterns::fairness::outline_runs;
    let RippledTube { source, triangles, weld, source_uv, graded_3d } = rippled_tube(0.04);
    let outline = |bend_weight: f64| {
        let options = GradeOptions { arap: ArapOptions { bend_weight, ..Default::default() }, ..Default::default() };
        let graded = grade_patterns_from_source(&graded_3d, &triangles, &weld, Some(&source_uv), Some(&source), &options).unwrap();
        let mut wiggle = 0.0f64;
        for panel in &graded.panels {
            let local = |uv: &[Vec2]| panel.vertices.iter().map(|&v| uv[v as usize]).collect::<Vec<Vec2>>();
            for run in outline_runs(&panel.triangles, &local(&source_uv), &local(&graded.uv)) {
                wiggle = wiggle.max(run.wiggle_deg - run.source_wiggle_deg);
            }
        }
        let mismatch = graded.seams.iter().map(|s| s.mismatch).fold(0.0, f64::max);
        let stretch = graded.panels.iter().map(|p| p.stretch.l2_normalised).fold(1.0, f64::max);
        (wiggle, mismatch, stretch)
    };
    let (without, _, _) = outline(0.0);
    let (with, mismatch, stretch) = outline(ArapOptions::default().bend_weight);
    eprintln!("largest extra wiggle of a run: {without:.1}° without bends, {with:.1}° with; seams {:.3} mm, L² {stretch:.5}", mismatch * 1000.0);
    assert!(without > 20.0, "the ripple must reach the outline without bends ({without:.1}°)");
    assert!(with < 0.5 * without, "{with:.1}° against {without:.1}°");
    assert!(mismatch < 2e-4, "seams {mismatch} m");
    assert!(stretch < 1.01, "L² {stretch}");
}

/// A source-straight seam stays straight (#24): the rippled tube of the test above (a milder
/// ripple, ±2.5 mm along the surface), its side seams straight in the source pattern, graded with the bends inside straight runs weighted as
/// the others and as the default weighs them more.
#[test]
fn a_straight_seam_of_a_rippled_tube_grades_straight() {
    use regrade_core::patterns::fairness::{outline_runs, STRAIGHT, STRAIGHT_ALLOWANCE};
    let RippledTube { source, triangles, weld, source_uv, graded_3d } = rippled_tube(0.025);
    let bent = |straight_bend_factor: f64| {
        let options = GradeOptions { arap: ArapOptions { straight_bend_factor, ..Default::default() }, ..Default::default() };
        let graded = grade_patterns_from_source(&graded_3d, &triangles, &weld, Some(&source_uv), Some(&source), &options).unwrap();
        let mut off_chord = 0.0f64;
        for panel in &graded.panels {
            let local = |uv: &[Vec2]| panel.vertices.iter().map(|&v| uv[v as usize]).collect::<Vec<Vec2>>();
            for run in outline_runs(&panel.triangles, &local(&source_uv), &local(&graded.uv)).iter().filter(|r| r.source_straightness <= STRAIGHT) {
                off_chord = off_chord.max(run.straightness);
            }
        }
        let mismatch = graded.seams.iter().map(|s| s.mismatch).fold(0.0, f64::max);
        (off_chord, mismatch)
    };
    let (as_others, _) = bent(1.0);
    let (held, mismatch) = bent(ArapOptions::default().straight_bend_factor);
    eprintln!("largest distance of a source-straight run from its chord: {:.2} mm weighted as the others, {:.2} mm as default; seams {:.3} mm", as_others * 1e3, held * 1e3, mismatch * 1e3);
    assert!(as_others > STRAIGHT_ALLOWANCE, "the ripple must bend the seam beyond the allowance ({as_others} m)");
    assert!(held < 0.75 * as_others, "{held} m against {as_others} m");
    assert!(mismatch < 2e-4, "seams {mismatch} m");
}
