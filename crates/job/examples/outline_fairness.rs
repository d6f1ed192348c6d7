//! Outline fairness of graded patterns (`regrade_core::patterns::fairness`), for a look at one
//! result: `cargo run --release -p regrade-job --example outline_fairness -- SOURCE_GARMENT.glb GRADED.glb`
//! prints, per garment, the runs, the wiggly runs, the straight runs that bent, the runs whose
//! curve on the 3D garment turns more than its source curve allows (`OutlineRun3d`), and the worst.

use glam::Vec2;
use regrade_core::patterns::charts::panels;
use regrade_core::patterns::fairness::{outline_runs, OutlineRun3d};
use regrade_formats::read_gltf;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [source, graded] = args.as_slice() else {
        eprintln!("usage: outline_fairness SOURCE_GARMENT.glb GRADED.glb");
        std::process::exit(2);
    };
    let read = |path: &str| read_gltf(&std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"))).unwrap_or_else(|e| panic!("{path}: {e}"));
    let (source, graded) = (read(source), read(graded));
    for mesh in &source.meshes {
        let (Some(source_uv), Some(out)) = (&mesh.uv, graded.meshes.iter().find(|m| m.name == mesh.name)) else { continue };
        let Some(graded_uv) = &out.uv else { continue };
        let (mut runs, mut wiggly, mut bent, mut rippled, mut worst) = (0, 0, 0, 0, (0.0f64, String::new()));
        for (index, panel) in panels(mesh.mesh.positions.len(), &mesh.mesh.triangles).iter().enumerate() {
            let local = |uv: &[Vec2]| panel.vertices.iter().map(|&v| uv[v as usize]).collect::<Vec<Vec2>>();
            for run in outline_runs(&panel.triangles, &local(source_uv), &local(graded_uv)) {
                runs += 1;
                wiggly += run.wiggly() as usize;
                bent += run.bent() as usize;
                rippled += OutlineRun3d::of(&run, |v| panel.vertices[v as usize] as usize, &mesh.mesh.positions, &out.mesh.positions).wiggly() as usize;
                let excess = run.wiggle_deg - run.source_wiggle_deg;
                if excess > worst.0 {
                    worst = (excess, format!("panel {}: {:.0} mm run, {:.0}° (source {:.0}°)", index + 1, run.length * 1000.0, run.wiggle_deg, run.source_wiggle_deg));
                }
            }
        }
        println!("{}: {runs} runs, {wiggly} wiggly, {bent} straight runs bent, {rippled} rippled in 3D; worst {}", mesh.name, worst.1);
    }
}
