//! End-to-end properties of the pipeline on synthetic characters (ALGORITHM.md, "Properties
//! that tests must check").

use std::ops::ControlFlow;

use glam::{DQuat, DVec3, Vec3};

use super::*;
use crate::baselines::{axis_aligned_scaling, proportional_scaling_only, skinning_transfer};
use crate::character::Garment;
use crate::metrics::{fit_error, normal_deviation, penetrating_layer_vertices, penetrating_vertices, relative_location_error};
use crate::test_support::{a_line_skirt, tight_band, BodyParams};

fn source_params() -> BodyParams {
    BodyParams::default()
}

/// Shorter, wider hips and waist, a belly: collisions on the front.
fn curvy_params() -> BodyParams {
    BodyParams { height: 1.5, hip_scale: 1.15, waist_scale: 1.12, belly: 0.035, ..BodyParams::default() }
}

/// A low, large belly under the skirt's loose part: the skirt must get more fabric.
fn pregnant_params() -> BodyParams {
    BodyParams { belly: 0.06, belly_height: 0.45, hip_scale: 1.05, ..BodyParams::default() }
}

fn tall_params() -> BodyParams {
    BodyParams { height: 1.8, hip_scale: 0.95, waist_scale: 1.05, leg_scale: 1.1, ..BodyParams::default() }
}

fn skirt() -> Garment {
    a_line_skirt(&source_params(), 26, 48, 0.005, 1.5, 0.30)
}

fn run(target: &Character, layers: &[Garment], options: &TransferOptions) -> TransferResult {
    transfer(&source_params().character(), target, layers, options, &mut |_| ControlFlow::Continue(())).expect("transfer")
}

fn size(p: &[Vec3]) -> f32 {
    crate::mesh::Aabb::from_points(p.iter().copied()).size().length()
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x.distance(*y)).fold(0.0, f32::max)
}

#[test]
fn identity_transfer_gives_back_the_source_garment() {
    let g = skirt();
    let r = run(&source_params().character(), &[g.clone()], &TransferOptions::default());
    let l = &r.layers[0];
    let err = max_distance(&l.positions, &g.mesh.positions);
    assert!(err <= 1e-6 * size(&g.mesh.positions), "identity error {err} m");
    assert_eq!(l.collisions_left, 0);
}

#[test]
fn rigid_motion_of_the_target_moves_the_result_rigidly() {
    let g = skirt();
    let target = curvy_params().character();
    let base = run(&target, &[g.clone()], &TransferOptions::default());
    let q = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, -0.2).normalize(), 0.6);
    let shift = DVec3::new(0.4, -0.1, 1.2);
    let mv = |p: Vec3| (q * p.as_dvec3() + shift).as_vec3();
    let mut moved = target.clone();
    moved.body.positions.iter_mut().for_each(|p| *p = mv(*p));
    moved.skeleton.joints.iter_mut().for_each(|j| j.position = mv(j.position));
    let r = run(&moved, &[g.clone()], &TransferOptions::default());
    let expect: Vec<Vec3> = base.layers[0].positions.iter().map(|&p| mv(p)).collect();
    let err = max_distance(&r.layers[0].positions, &expect);
    eprintln!("rigid motion error {err} m, size {}", size(&expect));
    assert!(err <= 1e-4 * size(&expect), "rigid error {err}");
    // And the identity under a rigid motion is exact to rounding.
    let mut src_moved = source_params().character();
    src_moved.body.positions.iter_mut().for_each(|p| *p = mv(*p));
    src_moved.skeleton.joints.iter_mut().for_each(|j| j.position = mv(j.position));
    let r = run(&src_moved, &[g.clone()], &TransferOptions::default());
    let expect: Vec<Vec3> = g.mesh.positions.iter().map(|&p| mv(p)).collect();
    let err = max_distance(&r.layers[0].positions, &expect);
    assert!(err <= 1e-6 * size(&expect) * 4.0, "rigid identity error {err}");
}

fn assert_monotone(history: &[EnergyRecord]) {
    for w in history.windows(2) {
        if w[0].collision_step == w[1].collision_step {
            let (a, b) = (w[0].energy.total, w[1].energy.total);
            assert!(b <= a * (1.0 + 1e-9) + 1e-9, "energy rose {a} → {b} at step {}", w[1].collision_step);
        }
    }
}

#[test]
fn energy_never_increases_within_a_constraint_set_with_both_solvers() {
    for solver in [SolverKind::Cholesky, SolverKind::ConjugateGradient { relative_tolerance: 1e-10, max_iterations: 2000 }] {
        let o = TransferOptions { solver, ..TransferOptions::default() };
        let r = run(&curvy_params().character(), &[skirt()], &o);
        let h = &r.layers[0].energy_history;
        assert!(h.len() > 3);
        assert_monotone(h);
    }
    // With a stretch floor high enough to hold most triangles (the local step is then the
    // nearest map with large enough singular values) and without one (the paper).
    for shape_min_stretch in [0.98, 0.0] {
        let o = TransferOptions { shape_min_stretch, ..TransferOptions::default() };
        let r = run(&curvy_params().character(), &[skirt()], &o);
        assert_monotone(&r.layers[0].energy_history);
    }
}

#[test]
fn cholesky_and_cg_agree() {
    let mut o = TransferOptions::default();
    o.collisions.enabled = false;
    let chol = run(&tall_params().character(), &[skirt()], &o);
    o.solver = SolverKind::ConjugateGradient { relative_tolerance: 1e-12, max_iterations: 5000 };
    let cg = run(&tall_params().character(), &[skirt()], &o);
    let err = max_distance(&chol.layers[0].positions, &cg.layers[0].positions);
    eprintln!("cholesky vs cg: {err} m");
    assert!(err < 1e-4, "{err}");
}

struct Report {
    method_loose: f64,
    scaling_loose: f64,
    skinning_loose: f64,
    axis_loose: f64,
}

fn deviation_report(target: &Character, g: &Garment, r: &LayerResult) -> Report {
    let src = source_params().character();
    let tri = &g.mesh.triangles;
    // Tight set per original triangle: welded triangles keep the order of the non-degenerate ones.
    let tight = &r.tight_initial;
    let nd = |p: &[Vec3]| normal_deviation(&g.mesh.positions, p, tri, tight).loose.mean;
    let scaling = proportional_scaling_only(&src, target, &[g.clone()], &TransferOptions::default()).unwrap();
    let skin = skinning_transfer(&src.body, &target.body, &g.mesh.positions);
    let axis = axis_aligned_scaling(&src.body, &target.body, &g.mesh.positions);
    Report { method_loose: nd(&r.positions), scaling_loose: nd(&scaling[0]), skinning_loose: nd(&skin), axis_loose: nd(&axis) }
}

#[test]
fn loose_skirt_keeps_its_shape_better_than_the_baselines_and_does_not_penetrate() {
    let g = skirt();
    for (name, params) in [("curvy", curvy_params()), ("tall", tall_params()), ("pregnant", pregnant_params())] {
        let target = params.character();
        let r = run(&target, &[g.clone()], &TransferOptions::default());
        let l = &r.layers[0];
        let rep = deviation_report(&target, &g, l);
        let inside = penetrating_vertices(&target.body.positions, &target.body.triangles, &l.positions);
        eprintln!(
            "{name}: normal deviation (loose, mean °) method {:.2} / scaling {:.2} / skinning {:.2} / axis {:.2}; \
             iterations {} collision steps {} resolved {} left {} inside {}",
            rep.method_loose, rep.scaling_loose, rep.skinning_loose, rep.axis_loose, l.iterations, l.collision_steps,
            l.collisions_resolved, l.collisions_left, inside.len()
        );
        assert!(inside.is_empty(), "{name}: {} vertices inside the body", inside.len());
        assert!(rep.method_loose < 0.5 * rep.scaling_loose, "{name}: method {} vs scaling {}", rep.method_loose, rep.scaling_loose);
        assert!(rep.method_loose < rep.skinning_loose, "{name}: method {} vs skinning {}", rep.method_loose, rep.skinning_loose);
    }
}

#[test]
fn hem_keeps_its_place_along_the_leg_and_the_waistband_its_fit() {
    let g = skirt();
    let src = source_params().character();
    for (name, params) in [("curvy", curvy_params()), ("tall", tall_params()), ("pregnant", pregnant_params())] {
        let target = params.character();
        let r = run(&target, &[g.clone()], &TransferOptions::default());
        let l = &r.layers[0];
        // Hem = the lowest boundary loop; its height relative to the knee, as a parameter along
        // the Hips→Knee bone, must be kept.
        let knee_param = |ch: &Character, y: f32| {
            let hips = ch.skeleton.joints[1].position.y;
            let knee = ch.skeleton.joints[6].position.y;
            (hips - y) / (hips - knee)
        };
        let hem_y_src = g.mesh.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
        let hem: Vec<usize> = (0..g.mesh.vertex_count()).filter(|&i| (g.mesh.positions[i].y - hem_y_src).abs() < 1e-5).collect();
        let leg_length = target.skeleton.joints[1].position.y - target.skeleton.joints[6].position.y;
        let errors: Vec<f32> = hem
            .iter()
            .map(|&i| (knee_param(&target, l.positions[i].y) - knee_param(&src, g.mesh.positions[i].y)).abs() * leg_length)
            .collect();
        let mean = errors.iter().sum::<f32>() / errors.len() as f32;
        let max = errors.iter().copied().fold(0.0, f32::max);
        let heights: Vec<f32> = hem.iter().map(|&i| l.positions[i].y).collect();
        let spread = heights.iter().copied().fold(f32::NEG_INFINITY, f32::max) - heights.iter().copied().fold(f32::INFINITY, f32::min);
        let rle = relative_location_error(
            &src.skeleton,
            &target.skeleton,
            &TransferOptions::default().bones,
            &l.welded_source,
            &l.welded_positions,
            &l.primary_bone,
            &l.feature_vertices,
        );
        let fit = fit_error(
            (&src.body.positions, &src.body.triangles),
            (&target.body.positions, &target.body.triangles),
            &l.welded_source,
            &l.welded_positions,
            &l.welded_triangles,
            &l.tight_initial,
        );
        eprintln!(
            "{name}: hem along-leg error mean {:.1} mm max {:.1} mm, hem spread {:.1} mm; boundary relative location along {:.1} / around {:.1} mm (mean); \
             fit error mean {:.2} mm p95 {:.2} mm over {} vertices, threshold {:.1} mm",
            mean * 1000.0, max * 1000.0, spread * 1000.0, rle.along_mm.mean, rle.around_mm.mean,
            fit.millimetres.mean, fit.millimetres.p95, fit.millimetres.count, l.tight_threshold * 1000.0
        );
        assert!(mean < 0.015, "{name}: hem moved {mean} m along the leg");
        assert!(fit.millimetres.count > 0);
        assert!(fit.millimetres.mean < 3.0, "{name}: fit error {} mm", fit.millimetres.mean);
    }
}

#[test]
fn two_layers_do_not_interpenetrate() {
    let sp = source_params();
    let inner = a_line_skirt(&sp, 22, 48, 0.003, 1.25, 0.36);
    let mut outer = a_line_skirt(&sp, 26, 48, 0.010, 1.5, 0.30);
    outer.name = "overskirt".into();
    let target = pregnant_params().character();
    let r = run(&target, &[inner, outer], &TransferOptions::default());
    let (li, lo) = (&r.layers[0], &r.layers[1]);
    let inside_body: usize = r.layers.iter().map(|l| penetrating_vertices(&target.body.positions, &target.body.triangles, &l.positions).len()).sum();
    let behind = penetrating_layer_vertices(&li.welded_positions, &li.welded_triangles, &li.outward_winding, &lo.welded_positions, 0.05, 0.0005);
    eprintln!("layers: inside body {inside_body}, outer behind inner {}, collisions left {}/{}", behind.len(), li.collisions_left, lo.collisions_left);
    assert_eq!(inside_body, 0);
    assert!(behind.is_empty(), "{} outer vertices behind the inner layer", behind.len());
    let m = crate::metrics::layer_metrics(&source_params().character(), &target, lo, None, &[li], &TransferOptions::default(), glam::DQuat::IDENTITY);
    assert_eq!((m.inside_body, m.behind_inner_layers), (0, 0));
    assert!(m.normal_deviation.all.mean > 0.0 && m.fit.millimetres.count > 0);
}

#[test]
fn band_is_tight_and_keeps_its_offset() {
    let sp = source_params();
    let band = tight_band(&sp, 8, 48, 0.004, 0.61, 0.53);
    let target = curvy_params().character();
    let r = run(&target, &[band], &TransferOptions::default());
    let l = &r.layers[0];
    let tight = l.tight_initial.iter().filter(|&&t| t).count();
    assert!(tight * 10 >= l.tight_initial.len() * 9, "only {tight} of {} tight", l.tight_initial.len());
    let src = sp.character();
    let fit = fit_error(
        (&src.body.positions, &src.body.triangles),
        (&target.body.positions, &target.body.triangles),
        &l.welded_source,
        &l.welded_positions,
        &l.welded_triangles,
        &l.tight_initial,
    );
    eprintln!("band fit error mean {:.2} mm max {:.2} mm", fit.millimetres.mean, fit.millimetres.max);
    assert!(fit.millimetres.mean < 2.0 && fit.millimetres.max < 5.0);
}

#[test]
fn cancelling_returns_the_cancelled_error() {
    let mut calls = 0;
    let err = transfer(&source_params().character(), &curvy_params().character(), &[skirt()], &TransferOptions::default(), &mut |p| {
        calls += 1;
        if p.phase == Phase::Optimisation && p.iteration == 1 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap_err();
    assert_eq!(err.code(), "cancelled");
    assert!(calls > 2);
}

#[test]
fn bad_inputs_are_typed_errors_not_panics() {
    let src = source_params().character();
    let mut other = src.clone();
    other.body.triangles.pop();
    let identity_only = TransferOptions { correspondence: CorrespondenceKind::SameTopology, ..TransferOptions::default() };
    let e = transfer(&src, &other, &[skirt()], &identity_only, &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "topology_mismatch");
    let mut nan = src.clone();
    nan.skeleton.joints[2].position.x = f32::NAN;
    let e = transfer(&src, &nan, &[skirt()], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "bad_input");
    let mut renamed = src.clone();
    renamed.skeleton.joints[6].name = "Kneecap".into();
    let e = transfer(&src, &renamed, &[skirt()], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "skeleton_mismatch");
    let empty = Character::default();
    let e = transfer(&empty, &src, &[skirt()], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "no_body");
    let mut g = skirt();
    g.mesh.triangles.push([0, 1, 99_999]);
    let e = transfer(&src, &src, &[g], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "bad_input");
    let mut g = skirt();
    g.uv = None;
    let t0 = g.mesh.triangles[0];
    let extra = g.mesh.positions.len() as u32;
    g.mesh.positions.push(Vec3::new(0.0, 2.0, 0.0));
    g.mesh.positions.push(Vec3::new(0.1, 2.0, 0.0));
    g.mesh.triangles.push([t0[0], t0[1], extra]);
    g.mesh.triangles.push([t0[1], t0[0], extra + 1]);
    let e = transfer(&src, &src, &[g], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "non_manifold");
}

/// `iterations_per_step` with the paper's pinning: one iteration after each collision step, the last
/// step's optimisation run to the tolerance. Fewer iterations; still nothing inside, the
/// energy still never rises within a constraint set, and about the same design.
#[test]
fn one_iteration_per_collision_step_ends_converged_and_outside_the_body() {
    let g = skirt();
    let target = pregnant_params().character();
    let full = run(&target, &[g.clone()], &TransferOptions::paper());
    let mut o = TransferOptions::paper();
    o.collisions.iterations_per_step = 1;
    let cut = run(&target, &[g.clone()], &o);
    let (f, c) = (&full.layers[0], &cut.layers[0]);
    assert!(f.collision_steps > 2, "the test needs collisions ({} steps)", f.collision_steps);
    assert!(c.iterations < f.iterations, "iterations {} vs {}", c.iterations, f.iterations);
    assert!(penetrating_vertices(&target.body.positions, &target.body.triangles, &c.positions).is_empty());
    assert_eq!(c.collisions_left, 0);
    assert_monotone(&c.energy_history);
    // Steps ran one iteration (a step whose detection then found nothing also ran on to the
    // tolerance), and the last one ended converged.
    let last = c.energy_history.last().expect("iterations").collision_step;
    let single = (1..last).filter(|&step| c.energy_history.iter().filter(|r| r.collision_step == step).count() == 1).count();
    assert!(single * 5 >= (last - 1) * 4, "{single} of {} steps ran one iteration", last - 1);
    // Within a step the iterations are numbered 0, 1, 2, … (the finishing ones go on).
    for step in 0..=last {
        let numbers: Vec<usize> = c.energy_history.iter().filter(|r| r.collision_step == step).map(|r| r.iteration).collect();
        assert_eq!(numbers, (0..numbers.len()).collect::<Vec<_>>(), "step {step}");
    }
    let tail: Vec<f64> = c.energy_history.iter().filter(|r| r.collision_step == last).map(|r| r.energy.total).collect();
    let (a, b) = (tail[tail.len() - 2], tail[tail.len() - 1]);
    assert!(a - b <= o.relative_tolerance * a, "last step not converged: {a} → {b}");
    let (nf, nc) = (deviation_report(&target, &g, f).method_loose, deviation_report(&target, &g, c).method_loose);
    eprintln!("loose normal deviation: to the tolerance {nf:.3}°, one iteration per step {nc:.3}°; iterations {} → {}", f.iterations, c.iterations);
    assert!((nc - nf).abs() < 0.25, "{nf} vs {nc}");
}

/// With the paper's pinning, the band option resolves every colliding vertex near the top of the front in one step:
/// fewer steps, still nothing inside and the same normal deviation.
#[test]
fn a_collision_band_takes_fewer_steps_and_ends_outside_the_body() {
    let g = skirt();
    let target = pregnant_params().character();
    let pairs = run(&target, &[g.clone()], &TransferOptions::paper());
    let mut o = TransferOptions::paper();
    o.collisions.batch_band_cm = 1.0;
    let band = run(&target, &[g.clone()], &o);
    let (p, b) = (&pairs.layers[0], &band.layers[0]);
    assert!(p.collision_steps > 2, "the test needs collisions ({} steps)", p.collision_steps);
    assert!(b.collision_steps < p.collision_steps, "steps {} vs {}", b.collision_steps, p.collision_steps);
    assert!(b.collisions_resolved > 2 * b.collision_steps, "{} resolved in {} steps", b.collisions_resolved, b.collision_steps);
    assert!(penetrating_vertices(&target.body.positions, &target.body.triangles, &b.positions).is_empty());
    assert_eq!(b.collisions_left, 0);
    assert_monotone(&b.energy_history);
    let (np, nb) = (deviation_report(&target, &g, p).method_loose, deviation_report(&target, &g, b).method_loose);
    eprintln!("loose normal deviation: two per step {np:.3}° in {} steps, 1 cm band {nb:.3}° in {} steps", p.collision_steps, b.collision_steps);
    assert!((nb - np).abs() < 0.25, "{np} vs {nb}");
}

/// A skirt of about 8k triangles (the paper's dress size) on the low-belly target: prints
/// the time per phase (the 1 s budget is for release builds; the test profile is opt-level 2).
#[test]
fn eight_thousand_triangle_skirt_is_fast() {
    let g = a_line_skirt(&source_params(), 60, 72, 0.005, 1.5, 0.30);
    assert!(g.mesh.triangle_count() > 8000);
    let target = pregnant_params().character();
    fn now() -> f64 {
        use std::time::{SystemTime, UNIX_EPOCH};
        SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
    }
    let o = TransferOptions { clock: Some(now), ..TransferOptions::default() };
    let r = run(&target, &[g.clone()], &o);
    let l = &r.layers[0];
    let t = &r.timings;
    let inside = penetrating_vertices(&target.body.positions, &target.body.triangles, &l.positions);
    eprintln!(
        "8k skirt ({} triangles): total {:.3}s = prepare {:.3} + references {:.3} + scaling/tight {:.3} + optimisation {:.3} + collisions {:.3}; \
         iterations {}, collision steps {}, factorisations {}, inside {}",
        g.mesh.triangle_count(), t.total, t.prepare, t.reference_points, t.proportional_scaling, t.optimisation, t.collisions,
        l.iterations, l.collision_steps, l.factorisations, inside.len()
    );
    assert!(inside.is_empty());
    assert!(t.total < 20.0);
}

#[test]
fn level_hems_by_default_keep_identity_and_a_level_hem() {
    let g = skirt();
    let o = TransferOptions::default();
    assert!(o.hem.enabled && !TransferOptions::paper().hem.enabled);
    let r = run(&source_params().character(), &[g.clone()], &o);
    let err = max_distance(&r.layers[0].positions, &g.mesh.positions);
    assert!(err <= 1e-6 * size(&g.mesh.positions), "identity with the hem term: {err}");
    let target = pregnant_params().character();
    let r = run(&target, &[g.clone()], &o);
    let l = &r.layers[0];
    let hem_y = g.mesh.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
    let ys: Vec<f32> = (0..g.mesh.vertex_count()).filter(|&i| (g.mesh.positions[i].y - hem_y).abs() < 1e-5).map(|i| l.positions[i].y).collect();
    let spread = ys.iter().copied().fold(f32::NEG_INFINITY, f32::max) - ys.iter().copied().fold(f32::INFINITY, f32::min);
    let inside = penetrating_vertices(&target.body.positions, &target.body.triangles, &l.positions);
    assert!(spread < 0.002, "hem spread {spread} m");
    assert!(inside.is_empty());
    assert_monotone(&l.energy_history);
}

#[test]
fn skeleton_driven_correspondence_matches_identity_and_handles_other_topologies() {
    let g = skirt();
    for (name, params) in [("curvy", curvy_params()), ("pregnant", pregnant_params())] {
        let target = params.character();
        let identity = run(&target, &[g.clone()], &TransferOptions::default());
        let o = TransferOptions { correspondence: CorrespondenceKind::SkeletonDriven, ..TransferOptions::default() };
        let driven = run(&target, &[g.clone()], &o);
        let stats = |a: &[Vec3], b: &[Vec3]| {
            let gaps: Vec<f32> = a.iter().zip(b).map(|(x, y)| x.distance(*y)).collect();
            (gaps.iter().sum::<f32>() / gaps.len() as f32, gaps.iter().copied().fold(0.0, f32::max))
        };
        let (scaled_mean, scaled_max) = stats(&identity.layers[0].welded_scaled, &driven.layers[0].welded_scaled);
        let (mean, max) = stats(&identity.layers[0].positions, &driven.layers[0].positions);
        eprintln!(
            "{name}: skeleton-driven vs identity: scaling mean {:.2} max {:.2} mm, result mean {:.2} max {:.2} mm",
            scaled_mean * 1e3, scaled_max * 1e3, mean * 1e3, max * 1e3
        );
        // The two correspondences legitimately differ where the body widens unevenly (the
        // identity follows the surface parameterisation, the ray keeps the direction), and
        // collision steps may then pick other vertices: compare means.
        assert!(scaled_mean < 0.005 && mean < 0.005, "{name}: scaling {scaled_mean}, result {mean}");
    }
    // A target body meshed differently: the identity is impossible, Auto switches.
    let params = pregnant_params();
    let target = Character::new(params.body_with(61, 37), params.skeleton());
    let forced = TransferOptions { correspondence: CorrespondenceKind::SameTopology, ..TransferOptions::default() };
    let e = transfer(&source_params().character(), &target, &[g.clone()], &forced, &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "topology_mismatch");
    let r = run(&target, &[g.clone()], &TransferOptions::default());
    let l = &r.layers[0];
    let inside = penetrating_vertices(&target.body.positions, &target.body.triangles, &l.positions);
    let rep = deviation_report(&params.character(), &g, l);
    eprintln!("other topology: inside {}, loose deviation {:.2}° (scaling {:.2}°)", inside.len(), rep.method_loose, rep.scaling_loose);
    assert!(inside.is_empty());
    assert!(rep.method_loose < 0.5 * rep.scaling_loose);
}

#[test]
fn messy_inputs_do_not_panic() {
    use crate::test_support::lcg;
    let src = source_params().character();
    let mut rng = lcg(11);
    // A jittered skirt with collapsed and flipped triangles, some vertices inside the body.
    let mut g = skirt();
    for p in &mut g.mesh.positions {
        *p += Vec3::new(rng() as f32 - 0.5, rng() as f32 - 0.5, rng() as f32 - 0.5) * 0.04;
    }
    for k in (0..g.mesh.triangles.len()).step_by(37) {
        g.mesh.triangles[k].swap(1, 2);
    }
    let t0 = g.mesh.triangles[5];
    g.mesh.positions[t0[1] as usize] = g.mesh.positions[t0[0] as usize];
    // A target with flipped body triangles and a crushed region.
    let mut target = curvy_params().character();
    for k in (0..target.body.triangles.len()).step_by(97) {
        target.body.triangles[k].swap(0, 1);
    }
    for k in 0..40 {
        let i = (k * 53) % target.body.positions.len();
        target.body.positions[i] *= 0.8;
    }
    for options in [TransferOptions::default(), TransferOptions { solver: SolverKind::conjugate_gradient(), ..TransferOptions::default() }] {
        let src_c = src.clone();
        let target_c = target.clone();
        let g_c = g.clone();
        let outcome = std::panic::catch_unwind(move || {
            transfer(&src_c, &target_c, &[g_c], &options, &mut |_| ControlFlow::Continue(())).map(|r| r.layers[0].positions.len())
        });
        let outcome = outcome.expect("no panic on messy input");
        match outcome {
            Ok(n) => assert_eq!(n, g.mesh.vertex_count()),
            Err(e) => eprintln!("messy input: {} ({e})", e.code()),
        }
    }
    // Degenerate skeletons: a single joint, or all joints at one point.
    let mut one = src.clone();
    one.skeleton.joints.truncate(1);
    let e = transfer(&one, &one, &[skirt()], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "no_bones");
    let mut collapsed = src.clone();
    collapsed.skeleton.joints.iter_mut().for_each(|j| j.position = Vec3::ZERO);
    let e = transfer(&collapsed, &collapsed, &[skirt()], &TransferOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert_eq!(e.code(), "no_bones");
}

/// The contact method (the default) against the paper's pinning on the collision-heavy
/// targets: the energy never rises while the contact set stays the same, nothing is left
/// inside the body or crossing it, fewer iterations, and a design at least as well kept.
#[test]
fn contacts_end_outside_the_body_with_fewer_iterations_than_pinning() {
    let g = skirt();
    // With and without the loose target smoothing.
    for (name, params, smoothing) in [
        ("pregnant, targets as scaled", pregnant_params(), 0.0),
        (
            "pregnant",
            pregnant_params(),
            TransferOptions::default().loose_target_smoothing,
        ),
    ] {
        let target = params.character();
        let mut paper = TransferOptions::paper();
        paper.loose_target_smoothing = smoothing;
        let mut default = TransferOptions::default();
        default.loose_target_smoothing = smoothing;
        let pinned = run(&target, &[g.clone()], &paper);
        let contact = run(&target, &[g.clone()], &default);
        let (p, c) = (&pinned.layers[0], &contact.layers[0]);
        assert!(
            p.collision_steps > 2,
            "{name}: the test needs collisions ({} steps)",
            p.collision_steps
        );
        assert_monotone(&c.energy_history);
        assert_eq!(c.collisions_left, 0, "{name}");
        assert!(
            penetrating_vertices(&target.body.positions, &target.body.triangles, &c.positions)
                .is_empty(),
            "{name}"
        );
        let body = crate::spatial::Bvh::new(
            target.body.positions.iter().map(|p| p.as_dvec3()).collect(),
            target.body.triangles.clone(),
        );
        let garment: Vec<DVec3> = c.positions.iter().map(|p| p.as_dvec3()).collect();
        let crossing = crate::metrics::intersecting_edges(&body, &garment, &g.mesh.triangles);
        assert_eq!(crossing, 0, "{name}: edges crossing the body");
        assert!(
            c.contact_vertices.iter().any(|&v| v),
            "{name}: contacts were used"
        );
        assert!(
            c.tight_final == c.tight_initial,
            "{name}: contacts leave the tight set alone"
        );
        let (np, nc) = (
            deviation_report(&target, &g, p).method_loose,
            deviation_report(&target, &g, c).method_loose,
        );
        eprintln!(
            "{name}: pinned {np:.3}° in {} iterations, contacts {nc:.3}° in {} iterations",
            p.iterations, c.iterations
        );
        assert!(
            c.iterations < p.iterations,
            "{name}: iterations {} vs {}",
            c.iterations,
            p.iterations
        );
        assert!(nc <= np + 0.05, "{name}: {np} vs {nc}");
    }
}

/// Loose target smoothing: the identity stays the identity (a zero displacement stays zero),
/// and on a target with a bulge it lowers the normal deviation of the loose fabric while the
/// hem keeps its height along the leg.
#[test]
fn loose_target_smoothing_keeps_the_identity_and_lowers_the_deviation() {
    let g = skirt();
    let src = source_params().character();
    let same = run(&src, &[g.clone()], &TransferOptions::default());
    assert!(
        max_distance(&same.layers[0].positions, &g.mesh.positions) < 1e-6 * size(&g.mesh.positions)
    );
    let target = pregnant_params().character();
    let mut off = TransferOptions::default();
    off.loose_target_smoothing = 0.0;
    let (smooth, rough) = (
        run(&target, &[g.clone()], &TransferOptions::default()),
        run(&target, &[g.clone()], &off),
    );
    let (ns, nr) = (
        deviation_report(&target, &g, &smooth.layers[0]).method_loose,
        deviation_report(&target, &g, &rough.layers[0]).method_loose,
    );
    eprintln!("pregnant: loose normal deviation smoothed {ns:.3}°, as proportional scaling gives the targets {nr:.3}°");
    assert!(ns < nr, "{ns} vs {nr}");
}

/// The last resort (collisions::project_out): a contact loop stopped early with collisions
/// left (here by a step limit of 0; on bodies in the wild, a stall) still ends with no vertex
/// inside the body and no edge through it, reports how many vertices it moved and how far, and
/// moves nothing when the loop ends clean.
#[test]
fn a_stopped_contact_loop_is_still_intersection_free() {
    let g = skirt();
    let target = pregnant_params().character();
    let body = crate::spatial::Bvh::new(target.body.positions.iter().map(|p| p.as_dvec3()).collect(), target.body.triangles.clone());
    let intersections = |l: &LayerResult| {
        let garment: Vec<DVec3> = l.positions.iter().map(|p| p.as_dvec3()).collect();
        let inside = penetrating_vertices(&target.body.positions, &target.body.triangles, &l.positions).len();
        (inside, crate::metrics::intersecting_edges(&body, &garment, &g.mesh.triangles))
    };
    let mut stopped = TransferOptions::default();
    stopped.collisions.max_steps = 0;
    let mut pinned = TransferOptions::paper();
    pinned.collisions.max_steps = 0;
    let (s, p, full) = (run(&target, &[g.clone()], &stopped), run(&target, &[g.clone()], &pinned), run(&target, &[g.clone()], &TransferOptions::default()));
    let (s, p, full) = (&s.layers[0], &p.layers[0], &full.layers[0]);
    // Without the last resort (the paper's pinning has none) the skirt stays inside.
    let (p_inside, p_edges) = intersections(p);
    assert!(p_inside + p_edges > 0, "the test needs a loop stopped with collisions ({p_inside} inside, {p_edges} edges)");
    assert_eq!(intersections(s), (0, 0), "{} vertices moved, at most {} m", s.collisions_projected, s.collisions_projected_max);
    assert_eq!(s.collisions_left, 0);
    assert!(s.collisions_projected > 0);
    assert!(s.collisions_projected_max > 0.0 && s.collisions_projected_max < 0.1, "{} m", s.collisions_projected_max);
    assert_eq!((full.collisions_projected, full.collisions_projected_max), (0, 0.0));
    assert_eq!(intersections(full), (0, 0));
}
