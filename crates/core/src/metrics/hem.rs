//! Level hems (#20's design criterion beyond normals): a hem that is level on the source
//! should stay level on the target. The hems are the garment's lowest boundary loops on the
//! source (those whose mean height is within [`HEM_BAND`] of the lowest loop's: a dress has
//! one, trousers two); a hem's spread is the height of its highest vertex over its lowest,
//! measured along the vertical (+Y, glTF's up) in the source's facing.

use glam::Vec3;

use crate::mesh::{topology, TriMesh};

/// Loops whose mean height is within this of the lowest loop's are hems (metres).
pub const HEM_BAND: f32 = 0.05;

/// The largest height spread of a hem loop on the source and on the result (millimetres);
/// both 0 for a garment without boundary loops.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HemSpread {
    pub source_mm: f64,
    pub result_mm: f64,
}

/// [`HemSpread`] of `result` against `source` (welded positions of the same triangles).
pub fn hem_spread(source: &[Vec3], result: &[Vec3], triangles: &[[u32; 3]]) -> HemSpread {
    let loops = topology(&TriMesh::new(source.to_vec(), triangles.to_vec())).boundary_loops;
    let loops: Vec<&Vec<u32>> = loops.iter().filter(|l| l.len() >= 3).collect();
    let mean_height = |l: &Vec<u32>| l.iter().map(|&v| source[v as usize].y).sum::<f32>() / l.len() as f32;
    let lowest = loops.iter().map(|l| mean_height(l)).fold(f32::INFINITY, f32::min);
    let spread = |p: &[Vec3], l: &Vec<u32>| {
        let heights = l.iter().map(|&v| p[v as usize].y);
        (heights.clone().fold(f32::NEG_INFINITY, f32::max) - heights.fold(f32::INFINITY, f32::min)) as f64 * 1000.0
    };
    loops.iter().filter(|l| mean_height(l) <= lowest + HEM_BAND).fold(HemSpread::default(), |acc, l| HemSpread {
        source_mm: acc.source_mm.max(spread(source, l)),
        result_mm: acc.result_mm.max(spread(result, l)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An open cylinder (a tube skirt) of radius 0.3 from y = 0.5 to y = 1, `k` around.
    fn tube(k: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        for ring in 0..2 {
            for i in 0..k {
                let a = i as f32 / k as f32 * std::f32::consts::TAU;
                positions.push(Vec3::new(0.3 * a.cos(), 0.5 + 0.5 * ring as f32, 0.3 * a.sin()));
            }
        }
        let triangles = (0..k).flat_map(|i| {
            let j = (i + 1) % k;
            [[i, k + i, j], [j, k + i, k + j]]
        });
        (positions, triangles.collect())
    }

    #[test]
    fn a_level_hem_reads_zero_moved_rigidly_or_scaled_and_its_tilt_when_tilted() {
        let (source, triangles) = tube(24);
        let moved: Vec<Vec3> = source.iter().map(|p| *p * 1.3 + Vec3::new(0.2, -0.1, 0.4)).collect();
        let s = hem_spread(&source, &moved, &triangles);
        assert!(s.source_mm < 1e-3 && s.result_mm < 1e-3, "{s:?}");
        // Tilt the lower ring: its front rises by 4 cm over 0.6 m of diameter.
        let tilted: Vec<Vec3> = source.iter().map(|p| if p.y < 0.75 { *p + Vec3::Y * (0.04 * (p.z + 0.3) / 0.6) } else { *p }).collect();
        let t = hem_spread(&source, &tilted, &triangles);
        assert!((t.result_mm - 40.0).abs() < 1.0, "{t:?}");
    }
}
