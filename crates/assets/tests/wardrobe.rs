//! Verifies every shipped wardrobe garment (public/garments/*.glb, listed in
//! public/garments/index.json) on the real files, against the real source body
//! (public/characters/woman.glb): closed 2-manifold with boundary after welding the UV
//! seams, outward orientation, no degenerate triangles, mirror symmetry, zero vertices
//! inside the body (generalized winding number) and ≥ 2 mm clearance, the design's tight
//! offsets, level hems at the design's height (knee from the knee joints), named seams as
//! UV chart boundaries, L² stretch ≤ 1.01 per panel, names and materials, file sizes.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::PathBuf;

use glam::{DVec2, DVec3};
use regrade_core::mesh::{topology, weld};
use regrade_core::patterns::stretch::l2_stretch;
use regrade_core::spatial::Bvh;
use serde_json::Value;

fn public() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../public")
}

fn glb_json(bytes: &[u8]) -> Value {
    let length = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
    serde_json::from_slice(&bytes[20..20 + length]).expect("GLB JSON chunk")
}

struct Body {
    bvh: Bvh,
    knee: f64,
    /// |x| of the knee joints: inseams run inside it.
    knee_x: f64,
}

fn body() -> Body {
    let bytes = std::fs::read(public().join("characters/woman.glb")).expect("woman.glb");
    let dressed = regrade_formats::read_character(&bytes).expect("woman.glb is a character");
    let joint = |name: &str| dressed.character.skeleton.joints.iter().find(|j| j.name == name).expect("knee joint").position;
    let knee = 0.5 * (joint("calf_l").y + joint("calf_r").y) as f64;
    let knee_x = 0.5 * (joint("calf_l").x - joint("calf_r").x) as f64;
    let mesh = dressed.character.body;
    Body { bvh: Bvh::new(mesh.positions.iter().map(|p| p.as_dvec3()).collect(), mesh.triangles), knee, knee_x }
}

fn min_angle_degrees(p: [DVec3; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            (b - a).angle_between(c - a).to_degrees()
        })
        .fold(180.0, f64::min)
}

/// Checks one layer; returns a line of measurements for the log.
fn check_layer(file: &str, mesh_json: &Value, mesh: &regrade_formats::GltfMesh, body: &Body) -> String {
    let extras = mesh.extras.as_ref().unwrap_or_else(|| panic!("{file}: mesh extras"));
    let name = &mesh.name;
    assert!(extras["garment"].as_str().is_some_and(|g| !g.is_empty()), "{file}/{name}: garment name");
    assert!(mesh.material.as_ref().is_some_and(|m| !m.is_empty()), "{file}/{name}: material name");
    let attributes = &mesh_json["primitives"][0]["attributes"];
    assert!(attributes.get("NORMAL").is_some() && attributes.get("TEXCOORD_0").is_some(), "{file}/{name}: NORMAL and TEXCOORD_0");
    let positions: Vec<DVec3> = mesh.mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let triangles = &mesh.mesh.triangles;
    let uv: Vec<DVec2> = mesh.uv.as_ref().unwrap_or_else(|| panic!("{file}/{name}: UVs")).iter().map(|p| p.as_dvec2()).collect();

    // Panels: named vertex and triangle ranges that are exactly the UV charts.
    let panels = extras["panels"].as_array().unwrap_or_else(|| panic!("{file}/{name}: panels"));
    let mut panel_of_vertex = vec![usize::MAX; positions.len()];
    let mut panel_names = Vec::new();
    let mut max_stretch: f64 = 1.0;
    let mut worst_area: f64 = 0.0;
    for (k, panel) in panels.iter().enumerate() {
        let get = |key: &str| panel[key].as_u64().unwrap_or_else(|| panic!("{file}/{name}: panel {key}")) as usize;
        let (v0, vn, t0, tn) = (get("first_vertex"), get("vertex_count"), get("first_triangle"), get("triangle_count"));
        let pname = panel["name"].as_str().unwrap_or_else(|| panic!("{file}/{name}: panel name")).to_owned();
        panel_of_vertex[v0..v0 + vn].iter_mut().for_each(|p| *p = k);
        let local: Vec<[u32; 3]> = triangles[t0..t0 + tn]
            .iter()
            .map(|t| {
                assert!(t.iter().all(|&v| (v0..v0 + vn).contains(&(v as usize))), "{file}/{name}/{pname}: triangle outside its panel");
                t.map(|v| v - v0 as u32)
            })
            .collect();
        let s = l2_stretch(&uv[v0..v0 + vn], &positions[v0..v0 + vn], &local);
        assert_eq!(s.flipped, 0, "{file}/{name}/{pname}: flipped pattern triangles");
        assert!(s.l2 <= 1.01 && s.l2_normalised <= 1.01, "{file}/{name}/{pname}: L2 stretch {} (normalised {})", s.l2, s.l2_normalised);
        // True scale: the pattern's area is the panel's within 3 % (the seams are held at
        // their 3D lengths, so a doubly curved panel such as a bodice over the bust gains or
        // loses a little area inside: 2.3 % on the flared overskirt's front since the seams
        // are held as strongly as in the grading).
        assert!((s.area_ratio - 1.0).abs() < 0.03, "{file}/{name}/{pname}: pattern not at true scale ({})", s.area_ratio);
        worst_area = worst_area.max((s.area_ratio - 1.0).abs());
        max_stretch = max_stretch.max(s.l2).max(s.l2_normalised);
        panel_names.push(pname);
    }
    assert!(panel_of_vertex.iter().all(|&p| p != usize::MAX), "{file}/{name}: vertices outside every panel");

    // Degenerate triangles.
    let mut worst_angle: f64 = 180.0;
    for t in triangles {
        let p = t.map(|v| positions[v as usize]);
        let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        assert!(area > 1e-10, "{file}/{name}: degenerate triangle {t:?}");
        worst_angle = worst_angle.min(min_angle_degrees(p));
    }
    assert!(worst_angle > 5.0, "{file}/{name}: minimum angle {worst_angle}°");

    // Weld the UV seams: a 2-manifold with boundary, consistently oriented.
    let welded = weld(&mesh.mesh, mesh.uv.as_deref(), 1e-5);
    let w = &welded.mesh;
    assert_eq!(w.triangle_count(), triangles.len(), "{file}/{name}: welding collapsed triangles");
    let info = topology(w);
    assert!(info.is_edge_manifold(), "{file}/{name}: {} non-manifold edges", info.non_manifold_edges);
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for t in &w.triangles {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    assert!(directed.values().all(|&c| c == 1), "{file}/{name}: inconsistent orientation (a directed edge used twice)");
    for (v, fan) in info.vertex_triangles.iter().enumerate() {
        // One edge-connected fan per vertex (vertex manifold).
        let mut seen = vec![false; fan.len()];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(i) = stack.pop() {
            for j in 0..fan.len() {
                if !seen[j] {
                    let (a, b) = (w.triangles[fan[i] as usize], w.triangles[fan[j] as usize]);
                    let shared = a.iter().filter(|&&x| x != v as u32 && b.contains(&x)).count();
                    if shared > 0 {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        assert!(seen.iter().all(|&s| s), "{file}/{name}: non-manifold vertex {v}");
    }
    assert!(!info.boundary_loops.is_empty(), "{file}/{name}: a garment has a boundary (hem, waist)");

    // Seams: welded edges whose two triangles lie in different panels, all named.
    let mut seam_edges: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut seam_midpoints: BTreeMap<(usize, usize), Vec<DVec3>> = BTreeMap::new();
    let mut edge_panels: HashMap<[u32; 2], Vec<usize>> = HashMap::new();
    for (t, tri) in w.triangles.iter().enumerate() {
        let panel = panel_of_vertex[triangles[t][0] as usize];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edge_panels.entry([a.min(b), a.max(b)]).or_default().push(panel);
        }
    }
    for (edge, list) in &edge_panels {
        if list.len() == 2 && list[0] != list[1] {
            let key = (list[0].min(list[1]), list[0].max(list[1]));
            *seam_edges.entry(key).or_insert(0) += 1;
            let mid = 0.5 * (w.positions[edge[0] as usize] + w.positions[edge[1] as usize]).as_dvec3();
            seam_midpoints.entry(key).or_default().push(mid);
        }
    }
    let seams = extras["seams"].as_array().unwrap_or_else(|| panic!("{file}/{name}: seams"));
    let index_of = |n: &str| panel_names.iter().position(|p| p == n).unwrap_or_else(|| panic!("{file}/{name}: seam names unknown panel {n}"));
    let mut named: BTreeSet<(usize, usize)> = BTreeSet::new();
    let mut seam_names: BTreeSet<String> = BTreeSet::new();
    for seam in seams {
        let (a, b) = (index_of(seam["panels"][0].as_str().unwrap_or("")), index_of(seam["panels"][1].as_str().unwrap_or("")));
        let key = (a.min(b), a.max(b));
        assert!(seam_edges.get(&key).is_some_and(|&c| c >= 3), "{file}/{name}: seam {} is not a shared chart boundary", seam["name"]);
        named.insert(key);
        let seam_name = seam["name"].as_str().unwrap_or("").to_owned();
        // Where the seam runs: side seams at her sides, centre seams on the mirror plane,
        // inseams between the legs (inside the knee joints, below the crotch).
        let mids = seam_midpoints.get(&key).map(|m| m.as_slice()).unwrap_or(&[]);
        let count = |f: &dyn Fn(&DVec3) -> bool| mids.iter().filter(|m| f(m)).count();
        let placed = if seam_name.ends_with("side seam") {
            count(&|m| m.x.abs() > 0.12)
        } else if seam_name == "centre back seam" {
            count(&|m| m.x.abs() < 1e-3 && m.z < 0.0)
        } else if seam_name == "centre front seam" {
            count(&|m| m.x.abs() < 1e-3 && m.z > 0.0)
        } else if seam_name.ends_with("inseam") {
            count(&|m| m.x.abs() < body.knee_x && m.y < 0.7)
        } else {
            mids.len()
        };
        assert!(placed >= 3, "{file}/{name}: the {seam_name} does not run where it should");
        seam_names.insert(seam_name);
    }
    for key in seam_edges.keys() {
        assert!(named.contains(key), "{file}/{name}: unnamed seam between {} and {}", panel_names[key.0], panel_names[key.1]);
    }
    for required in ["left side seam", "right side seam", "centre back seam"] {
        assert!(seam_names.contains(required), "{file}/{name}: no {required}");
    }

    // The two sides of every seam have the same pattern length (they sew together).
    let panel_u32: Vec<u32> = panel_of_vertex.iter().map(|&p| p as u32).collect();
    let sewn = regrade_core::patterns::seams::seam_lengths(triangles, &panel_u32, &welded.welded_from, &uv);
    let worst_mismatch = sewn.iter().map(|s| s.mismatch).fold(0.0, f64::max);
    let longest = sewn.iter().map(|s| s.lengths.0.max(s.lengths.1)).fold(0.0, f64::max);
    // Within 1 mm (issue 5: the graded patterns, which keep the source's seam lengths,
    // must sew within 1 mm); the source patterns reach 0.3 mm.
    let worst_relative = sewn.iter().map(|s| s.mismatch / s.lengths.0.max(s.lengths.1).max(1e-9)).fold(0.0, f64::max);
    assert!(!sewn.is_empty(), "{file}/{name}: no sewn seams");
    let worst_seam = sewn.iter().max_by(|a, b| (a.mismatch / a.lengths.0.max(a.lengths.1)).total_cmp(&(b.mismatch / b.lengths.0.max(b.lengths.1))));
    let worst_panels = worst_seam.map(|s| (panel_names[s.panels.0 as usize].clone(), panel_names[s.panels.1 as usize].clone()));
    assert!(worst_mismatch <= 0.001 && worst_relative <= 0.005, "{file}/{name}: seam sides differ by {worst_mismatch} m ({:.2} %, worst between {worst_panels:?})", worst_relative * 100.0);

    // Mirror symmetry x → −x within 1 mm (hash grid of 2 mm cells).
    let cell = 0.002;
    let key = |p: DVec3| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64, (p.z / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, &p) in positions.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let mut worst_mirror: f64 = 0.0;
    for &p in &positions {
        let m = DVec3::new(-p.x, p.y, p.z);
        let (kx, ky, kz) = key(m);
        let mut best = f64::INFINITY;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &j in grid.get(&(kx + dx, ky + dy, kz + dz)).map(|v| v.as_slice()).unwrap_or(&[]) {
                        best = best.min(positions[j].distance(m));
                    }
                }
            }
        }
        worst_mirror = worst_mirror.max(best);
    }
    assert!(worst_mirror <= 0.001, "{file}/{name}: mirror asymmetry {worst_mirror} m");

    // Outside the body with clearance; outward orientation (normal away from the skin).
    let mut offset = vec![0.0; positions.len()];
    let mut inside = 0;
    for (i, &p) in positions.iter().enumerate() {
        offset[i] = body.bvh.closest_point(p).map(|c| c.distance_squared.sqrt()).unwrap_or(f64::INFINITY);
        if body.bvh.winding_number(p, 2.0) > 0.5 {
            inside += 1;
        }
    }
    let clearance = offset.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(inside, 0, "{file}/{name}: vertices inside the body");
    assert!(clearance >= 0.002, "{file}/{name}: clearance {clearance} m");
    // No triangle dips into the skin between its vertices (a long triangle over a bulge):
    // its centroid and edge midpoints are outside and ≥ 0.5 mm from the skin.
    let mut dipping = Vec::new();
    for t in triangles {
        let p = t.map(|v| positions[v as usize]);
        for q in [(p[0] + p[1] + p[2]) / 3.0, 0.5 * (p[0] + p[1]), 0.5 * (p[1] + p[2]), 0.5 * (p[2] + p[0])] {
            let d = body.bvh.closest_point(q).map(|c| c.distance_squared.sqrt()).unwrap_or(f64::INFINITY);
            if d < 0.0005 || body.bvh.winding_number(q, 2.0) > 0.5 {
                dipping.push((panel_names[panel_of_vertex[t[0] as usize]].clone(), (q * 1e3).round() / 1e3, (d * 1e4).round() / 10.0));
                break;
            }
        }
    }
    assert!(dipping.is_empty(), "{file}/{name}: {} triangles dip into the skin (panel, point): {dipping:?}", dipping.len());
    // Orientation: consistent (every welded directed edge used once, checked above), and
    // outward: where the skin is near (≤ 10 cm) every normal points away from the closest
    // skin point, farther out away from the layer's vertical axis (a hem around the ankles
    // is nearest to the feet). In a crease (a sleeve's underside in the armpit) the nearest
    // skin can be the other body part, on the normal's side: such a triangle still faces
    // out if the skin it wraps is right behind it (the segment back along the normal meets
    // the skin within three times the nearest distance plus 1 cm). A triangle turned inside out
    // has no skin behind it.
    let axis_z = positions.iter().map(|p| p.z).sum::<f64>() / positions.len() as f64;
    let mut inward = 0;
    let mut inward_at = Vec::new();
    let mut creases = 0;
    for t in triangles {
        let p = t.map(|v| positions[v as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let centroid = (p[0] + p[1] + p[2]) / 3.0;
        let skin = body.bvh.closest_point(centroid).map(|c| c.point).unwrap_or(DVec3::ZERO);
        let radial = DVec3::new(centroid.x, 0.0, centroid.z - axis_z);
        let near = skin.distance(centroid);
        let away = if near <= 0.10 { n.dot(centroid - skin) } else { n.dot(radial) };
        if away <= 0.0 {
            let behind = centroid - n.normalize() * (3.0 * near + 0.01);
            if near <= 0.10 && !body.bvh.segment_hits(centroid, behind, 1e-9).is_empty() {
                creases += 1;
                continue;
            }
            inward += 1;
            inward_at.push((panel_names[panel_of_vertex[t[0] as usize]].clone(), (centroid * 1e3).round() / 1e3));
        }
    }
    assert_eq!(inward, 0, "{file}/{name}: triangles facing the body (panel, centroid): {inward_at:?}");

    // Tight where the design says, loose at the hem.
    let design = &extras["design"];
    let mut tight_report = String::new();
    for tight in design["tight"].as_array().unwrap_or_else(|| panic!("{file}/{name}: design.tight")) {
        let wanted: Vec<usize> = tight["panels"].as_array().into_iter().flatten().map(|p| index_of(p.as_str().unwrap_or(""))).collect();
        let range = tight["height_range_m"].as_array().map(|r| (r[0].as_f64().unwrap_or(f64::MIN), r[1].as_f64().unwrap_or(f64::MAX)));
        let in_range = |v: usize| range.is_none_or(|(lo, hi)| (lo..=hi).contains(&positions[v].y));
        let mut values: Vec<f64> =
            (0..positions.len()).filter(|&v| wanted.contains(&panel_of_vertex[v]) && in_range(v)).map(|v| offset[v]).collect();
        values.sort_by(f64::total_cmp);
        assert!(!values.is_empty(), "{file}/{name}: tight panels without vertices");
        let (max, median) = (values[values.len() - 1], values[values.len() / 2]);
        let allowed = tight["max_offset_m"].as_f64().unwrap_or(0.0);
        assert!(max <= allowed, "{file}/{name}: tight offset {max} m above the design's {allowed} m");
        if let Some(m) = tight["median_offset_max_m"].as_f64() {
            assert!(median <= m, "{file}/{name}: tight median offset {median} m above {m} m");
        }
        tight_report += &format!(" tight[{} .. {:.1} mm, median {:.1} mm, max {:.1} mm]", values.len(), values[0] * 1e3, median * 1e3, max * 1e3);
    }

    for loose in design["loose"].as_array().into_iter().flatten() {
        let wanted: Vec<usize> = loose["panels"].as_array().into_iter().flatten().map(|p| index_of(p.as_str().unwrap_or(""))).collect();
        let mut values: Vec<f64> = (0..positions.len()).filter(|&v| wanted.contains(&panel_of_vertex[v])).map(|v| offset[v]).collect();
        values.sort_by(f64::total_cmp);
        assert!(!values.is_empty(), "{file}/{name}: loose panels without vertices");
        let median = values[values.len() / 2];
        let wanted_median = loose["median_offset_min_m"].as_f64().unwrap_or(0.0);
        assert!(median >= wanted_median, "{file}/{name}: loose median offset {median} m below {wanted_median} m");
        tight_report += &format!(" loose[median {:.1} mm]", median * 1e3);
    }

    // The hems: the boundary loops within 2 cm of the lowest one (two for trousers), level,
    // at the design's height.
    let mean_y = |l: &Vec<u32>| l.iter().map(|&v| w.positions[v as usize].y as f64).sum::<f64>() / l.len() as f64;
    let lowest = info.boundary_loops.iter().map(mean_y).fold(f64::INFINITY, f64::min);
    let hem_vertices: Vec<u32> = info.boundary_loops.iter().filter(|l| mean_y(l) < lowest + 0.02).flatten().copied().collect();
    let ys: Vec<f64> = hem_vertices.iter().map(|&v| w.positions[v as usize].y as f64).collect();
    let (lo, hi) = (ys.iter().cloned().fold(f64::INFINITY, f64::min), ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
    let hem_mean = ys.iter().sum::<f64>() / ys.len() as f64;
    let hem_design = design["hem_height_m"].as_f64().unwrap_or_else(|| panic!("{file}/{name}: design.hem_height_m"));
    assert!(hi - lo < 0.005, "{file}/{name}: hem spread {} m", hi - lo);
    assert!((hem_mean - hem_design).abs() < 0.01, "{file}/{name}: hem at {hem_mean} m, design {hem_design} m");
    if design["hem_reference"].as_str() == Some("knee") {
        let wanted = body.knee + design["hem_offset_from_reference_m"].as_f64().unwrap_or(0.0);
        assert!((hem_mean - wanted).abs() < 0.01, "{file}/{name}: hem {hem_mean} m, knee-derived {wanted} m");
    }
    let hem_offsets: Vec<f64> = hem_vertices.iter().map(|&v| {
        let p = w.positions[v as usize].as_dvec3();
        body.bvh.closest_point(p).map(|c| c.distance_squared.sqrt()).unwrap_or(0.0)
    }).collect();
    let hem_loose = hem_offsets.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(hem_loose > 0.01, "{file}/{name}: the hem hangs on the skin ({hem_loose} m)");

    format!(
        "{file}/{name}: {} tri ({creases} in creases), clearance {:.1} mm,{tight_report}, hem {:.4} m (knee {:.4}) spread {:.1} mm, hem offset ≥ {:.1} mm, max L2 {:.5} (area within {:.2} %), min angle {:.1}°, mirror {:.2} mm, {} sewn seams (longest {:.3} m, worst length mismatch {:.2} mm, {:.2} %), seams {:?}",
        triangles.len(), clearance * 1e3, hem_mean, body.knee, (hi - lo) * 1e3, hem_loose * 1e3, max_stretch, worst_area * 100.0, worst_angle, worst_mirror * 1e3, sewn.len(), longest, worst_mismatch * 1e3, worst_relative * 100.0, seam_names
    )
}

#[test]
fn every_shipped_garment_is_a_plausible_source_garment() {
    let body = body();
    let index: Value = serde_json::from_slice(&std::fs::read(public().join("garments/index.json")).expect("index.json")).expect("index JSON");
    let garments = index["garments"].as_array().expect("garments list");
    assert!(garments.len() >= 2, "the wardrobe has garments");
    let mut total = 0;
    for entry in garments {
        let file = entry["file"].as_str().expect("file");
        let bytes = std::fs::read(public().join(file)).expect("garment file");
        assert!(bytes.len() <= 1_100_000, "{file}: {} bytes", bytes.len());
        let json = glb_json(&bytes);
        let scene = regrade_formats::read_gltf(&bytes).expect("readable glTF");
        assert!(scene.skins.is_empty(), "{file}: garments are unskinned");
        let mut triangles = 0;
        for (k, mesh) in scene.meshes.iter().enumerate() {
            let mesh_json = json["meshes"].as_array().and_then(|m| m.iter().find(|j| j["name"].as_str() == Some(&mesh.name))).expect("mesh JSON");
            let indices = mesh_json["primitives"][0]["indices"].as_u64().expect("indices") as usize;
            assert_eq!(json["accessors"][indices]["componentType"].as_u64(), Some(5125), "{file}: u32 indices");
            assert_eq!(mesh.extras.as_ref().and_then(|e| e["layer"].as_u64()), Some(k as u64), "{file}: layers in order");
            eprintln!("{}", check_layer(file, mesh_json, mesh, &body));
            triangles += mesh.mesh.triangle_count();
        }
        assert_eq!(entry["triangles"].as_u64(), Some(triangles as u64), "{file}: index triangle count");
        // The paper's Table 1 range (5k–18k triangles a garment; its flamenco skirt ~18k).
        assert!((5_000..=18_500).contains(&triangles), "{file}: {triangles} triangles");
        total += bytes.len();
    }
    let mut public_size = 0u64;
    let mut stack = vec![public()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(dir).expect("public/") .flatten() {
            let meta = entry.metadata().expect("metadata");
            if meta.is_dir() { stack.push(entry.path()) } else { public_size += meta.len() }
        }
    }
    assert!(public_size < 20_000_000, "public/ is {public_size} bytes");
    eprintln!("wardrobe: {} bytes of garments, public/ {public_size} bytes", total);
}

/// Layers of one garment do not cross: every vertex of an outer layer is outside the
/// inner layer's tube (checked as: its distance to the axis exceeds the inner layer's at
/// the nearest inner vertex of the same height and angle, via closest points and a
/// generalized winding number of the inner layer closed by nothing — so use distance).
#[test]
fn outer_layers_clear_inner_layers() {
    let index: Value = serde_json::from_slice(&std::fs::read(public().join("garments/index.json")).expect("index.json")).expect("index JSON");
    for entry in index["garments"].as_array().expect("garments") {
        let file = entry["file"].as_str().expect("file");
        let scene = regrade_formats::read_gltf(&std::fs::read(public().join(file)).expect("file")).expect("glTF");
        for pair in scene.meshes.windows(2) {
            let inner = Bvh::new(pair[0].mesh.positions.iter().map(|p| p.as_dvec3()).collect(), pair[0].mesh.triangles.clone());
            let mut min_gap = f64::INFINITY;
            for &p in &pair[1].mesh.positions {
                let p = p.as_dvec3();
                let c = inner.closest_point(p).expect("inner layer");
                let t = inner.triangles[c.triangle as usize].map(|v| inner.positions[v as usize]);
                let n = (t[1] - t[0]).cross(t[2] - t[0]);
                let signed = c.distance_squared.sqrt() * (p - c.point).dot(n).signum();
                min_gap = min_gap.min(signed);
            }
            assert!(min_gap >= 0.002, "{file}: {} comes within {min_gap} m of {} (or crosses it)", pair[1].name, pair[0].name);
            eprintln!("{file}: {} clears {} by ≥ {:.1} mm", pair[1].name, pair[0].name, min_gap * 1e3);
        }
    }
}

/// The shipped files are what the binary makes now, byte for byte, and it makes them the
/// same way twice (no hash-map order, no clock): regenerate into a scratch folder, compare.
#[test]
fn shipped_garments_are_reproducible() {
    let out = std::env::temp_dir().join(format!("regrade-wardrobe-test-{}", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_wardrobe"))
        .arg("--body")
        .arg(public().join("characters/woman.glb"))
        .arg("--out")
        .arg(&out)
        .status()
        .expect("the wardrobe binary runs");
    assert!(status.success(), "the wardrobe binary failed");
    let index = std::fs::read(public().join("garments/index.json")).expect("index.json");
    assert_eq!(std::fs::read(out.join("index.json")).expect("regenerated index"), index, "index.json is stale");
    let index: Value = serde_json::from_slice(&index).expect("index JSON");
    for entry in index["garments"].as_array().expect("garments") {
        let file = entry["file"].as_str().expect("file");
        let name = file.trim_start_matches("garments/");
        let shipped = std::fs::read(public().join(file)).expect("shipped garment");
        let fresh = std::fs::read(out.join(name)).expect("regenerated garment");
        assert!(shipped == fresh, "{file} differs from what the binary makes now");
    }
    let _ = std::fs::remove_dir_all(&out);
}
