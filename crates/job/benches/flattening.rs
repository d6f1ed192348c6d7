//! The pattern flattening methods on every shipped garment graded onto every shipped target
//! (not a test): `cargo bench -p regrade-job --bench flattening [-- GARMENT ...]`. Each
//! shipped pair is transferred once with the default options; then each graded garment is
//! flattened again by each method, and the table prints every method's L² stretch over all
//! panels, its worst seam mismatch and its time.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::time::Instant;

use regrade_core::patterns::arap::ArapOptions;
use regrade_core::patterns::{grade_patterns, GradeOptions, PatternStart};
use regrade_formats::read_gltf;
use regrade_job::{run_job, JobInput, JobOptions};

#[path = "../tests/support/shipped_files.rs"]
mod shipped_files;
use shipped_files::{read, stems};

fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(((v.len().max(1) - 1) as f64 * q).round() as usize).copied().unwrap_or(f64::NAN)
}

fn main() {
    let chosen: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let no_arap = ArapOptions { max_iterations: 0, ..Default::default() };
    let lscm = GradeOptions { start: PatternStart::Lscm, ..Default::default() };
    let methods = [
        ("LSCM", GradeOptions { arap: no_arap, stretch_limit: f64::INFINITY, ..lscm }),
        ("LSCM + ARAP", GradeOptions { stretch_limit: f64::INFINITY, ..lscm }),
        ("LSCM + least stretch", GradeOptions { arap: no_arap, stretch_limit: 1.0, ..lscm }),
        ("LSCM + ARAP + least stretch", GradeOptions { stretch_limit: 1.0, ..lscm }),
        ("default (best of source/LSCM + ARAP, least stretch above the limit)", GradeOptions::default()),
    ];
    let mut stretch: Vec<Vec<f64>> = vec![Vec::new(); methods.len()];
    let mut seams: Vec<Vec<f64>> = vec![Vec::new(); methods.len()];
    let mut seconds = vec![0.0; methods.len()];
    let source = read("characters", "woman");
    for garment in stems("garments").into_iter().filter(|g| chosen.is_empty() || chosen.contains(g)) {
        let garment_bytes = read("garments", &garment);
        let shipped = read_gltf(&garment_bytes).expect("the shipped garment reads");
        for target in stems("characters").into_iter().filter(|t| t != "woman") {
            let input = JobInput { source: &source, target: &read("characters", &target), garments: &[&garment_bytes] };
            let output = run_job(&input, &JobOptions::default(), &mut |_| ControlFlow::Continue(())).expect("the job runs");
            let scene = read_gltf(&output.glb).expect("the graded GLB reads back");
            for mesh in &scene.meshes {
                let Some(source_uv) = shipped.meshes.iter().find(|m| m.name == mesh.name).and_then(|m| m.uv.clone()) else { continue };
                // Split vertices at one 3D point are one garment vertex (the writer keeps them equal).
                let mut first: BTreeMap<[u32; 3], u32> = BTreeMap::new();
                let weld: Vec<u32> = mesh.mesh.positions.iter().enumerate().map(|(i, p)| *first.entry(p.to_array().map(f32::to_bits)).or_insert(i as u32)).collect();
                for (m, (_, options)) in methods.iter().enumerate() {
                    let started = Instant::now();
                    let graded = grade_patterns(&mesh.mesh.positions, &mesh.mesh.triangles, &weld, Some(&source_uv), options).expect("flattens");
                    seconds[m] += started.elapsed().as_secs_f64();
                    stretch[m].extend(graded.panels.iter().map(|p| p.stretch.l2_normalised));
                    seams[m].push(graded.seams.iter().map(|s| s.mismatch * 1000.0).fold(0.0, f64::max));
                }
            }
            eprintln!("{garment} → {target} done");
        }
    }
    println!("| method | panels | L2 ≤ 1.003 | L2 median | L2 90 % | L2 max | seam mismatch median (mm) | seam mismatch max (mm) | time (s) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (m, (name, _)) in methods.iter().enumerate() {
        let s = &stretch[m];
        println!(
            "| {name} | {} | {} | {:.5} | {:.5} | {:.4} | {:.3} | {:.3} | {:.1} |",
            s.len(),
            s.iter().filter(|&&x| x <= 1.003).count(),
            quantile(s, 0.5),
            quantile(s, 0.9),
            quantile(s, 1.0),
            quantile(&seams[m], 0.5),
            quantile(&seams[m], 1.0),
            seconds[m]
        );
    }
}
