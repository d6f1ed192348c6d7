//! Garments as other tools export them, through `run_job`.

use std::ops::ControlFlow;

use glam::{Vec2, Vec3};
use regrade_core::TriMesh;
use regrade_formats::{read_gltf, write_glb, GlbMaterial, GlbMesh, GlbScene};
use regrade_job::{run_job, JobInput, JobOptions, JobOutput};

#[path = "support/shipped_files.rs"]
mod shipped_files;
use shipped_files::read;

/// An unskinned garment mesh for a fixture file (the reader ignores the flat normals).
fn cloth(name: &str, positions: Vec<Vec3>, uvs: Option<Vec<Vec2>>, triangles: Vec<[u32; 3]>, material: &str, extras: Option<serde_json::Value>) -> GlbMesh {
    GlbMesh {
        name: name.into(),
        normals: vec![Vec3::Y; positions.len()],
        positions,
        uvs,
        skin: None,
        triangles,
        material: GlbMaterial { name: material.into(), base_color: [0.5; 4], ..Default::default() },
        extras,
        node_extras: None,
    }
}

/// A shipped garment rewritten with its texture coordinates times `unit` (CLO3D and
/// Marvelous Designer write their patterns in centimetres).
fn garment_with_uv_unit(stem: &str, unit: f32) -> Vec<u8> {
    let scene = read_gltf(&read("garments", stem)).expect("the shipped garment reads");
    let meshes = scene
        .meshes
        .iter()
        .map(|m| cloth(&m.name, m.mesh.positions.clone(), m.uv.as_ref().map(|uv| uv.iter().map(|&t| t * unit).collect()), m.mesh.triangles.clone(), &m.material.clone().unwrap_or_default(), m.extras.clone()))
        .collect();
    write_glb(&GlbScene { name: stem.into(), meshes, ..GlbScene::default() }).expect("written")
}

fn job(garment: &[u8]) -> JobOutput {
    let (source, target) = (read("characters", "woman"), read("characters", "girl"));
    let options = JobOptions::from_json(&serde_json::json!({ "baselines": false })).expect("options");
    run_job(&JobInput { source: &source, target: &target, garments: &[garment] }, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs")
}

fn texture_coordinates(glb: &[u8]) -> Vec<Vec2> {
    read_gltf(glb).expect("the output reads").meshes.iter().flat_map(|m| m.uv.clone().expect("graded patterns")).collect()
}

/// Patterns in centimetres grade as the same patterns in metres: every panel relative to its
/// source pattern, the same stretch and seams, the output's texture coordinates back in
/// centimetres, and a warning that says so (read as metres, no panel would grade from its
/// source pattern).
#[test]
fn patterns_in_centimetres_grade_as_the_same_patterns_in_metres() {
    let metres = job(&garment_with_uv_unit("a-line-skirt", 1.0));
    let centimetres = job(&garment_with_uv_unit("a-line-skirt", 100.0));
    let (m, c) = (metres.report.garments[0].patterns.as_ref().expect("patterns"), centimetres.report.garments[0].patterns.as_ref().expect("patterns"));
    assert!(m.panels.iter().all(|p| p.relative_to_source), "the metre patterns grade from their source");
    assert_eq!(c.panels.iter().filter(|p| p.relative_to_source).count(), m.panels.len(), "every centimetre panel grades from its source");
    assert!((c.l2_stretch_max - m.l2_stretch_max).abs() < 1e-4, "{} against {}", c.l2_stretch_max, m.l2_stretch_max);
    assert!((c.seam_length_mismatch_mm_max - m.seam_length_mismatch_mm_max).abs() < 0.05);
    let (tm, tc) = (texture_coordinates(&metres.glb), texture_coordinates(&centimetres.glb));
    let worst = tm.iter().zip(&tc).map(|(a, b)| (*a * 100.0 - *b).length()).fold(0.0f32, f32::max);
    assert!(worst < 0.05, "output texture coordinates in centimetres: {worst} cm off");
    assert!(metres.report.warnings.iter().all(|w| !w.contains("texture coordinates")), "{:?}", metres.report.warnings);
    assert!(centimetres.report.warnings.iter().any(|w| w.contains("in centimetres")), "{:?}", centimetres.report.warnings);
}

/// The triangles of each panel of a garment split at its seams (one vertex per pattern
/// corner): its triangles grouped by shared vertex indices, in order of first triangle.
fn panels(mesh: &TriMesh) -> Vec<Vec<usize>> {
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let mut parent: Vec<usize> = (0..mesh.vertex_count()).collect();
    for t in &mesh.triangles {
        for k in 1..3 {
            let (a, b) = (root(&mut parent, t[0] as usize), root(&mut parent, t[k] as usize));
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut by_root: Vec<(usize, Vec<usize>)> = Vec::new();
    for (i, t) in mesh.triangles.iter().enumerate() {
        let r = root(&mut parent, t[0] as usize);
        match by_root.iter_mut().find(|(q, _)| *q == r) {
            Some((_, list)) => list.push(i),
            None => by_root.push((r, vec![i])),
        }
    }
    by_root.into_iter().map(|(_, list)| list).collect()
}

/// A shipped garment as CLO3D and Marvelous Designer export it: one object per panel, its
/// texture coordinates in centimetres. Also the shipped vertex of every written vertex, in
/// the order a reader meets them.
fn garment_per_panel(stem: &str) -> (Vec<u8>, Vec<usize>, usize) {
    let scene = read_gltf(&read("garments", stem)).expect("the shipped garment reads");
    let m = &scene.meshes[0];
    let uv = m.uv.as_ref().expect("the shipped garment has its patterns");
    let mut original_of = Vec::new();
    let panels = panels(&m.mesh);
    let meshes: Vec<GlbMesh> = panels
        .iter()
        .enumerate()
        .map(|(p, triangles)| {
            let mut local: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
            let mut vertices = Vec::new();
            let triangles = triangles
                .iter()
                .map(|&t| {
                    m.mesh.triangles[t].map(|v| {
                        *local.entry(v).or_insert_with(|| {
                            vertices.push(v as usize);
                            vertices.len() as u32 - 1
                        })
                    })
                })
                .collect();
            original_of.extend(&vertices);
            cloth(&format!("{stem}-panel-{:02}", p + 1), vertices.iter().map(|&v| m.mesh.positions[v]).collect(), Some(vertices.iter().map(|&v| uv[v] * 100.0).collect()), triangles, &format!("fabric-{}", p % 3), None)
        })
        .collect();
    let glb = write_glb(&GlbScene { name: stem.into(), meshes, ..GlbScene::default() }).expect("written");
    (glb, original_of, panels.len())
}

/// The same file with every object's primitive moved into the first object's mesh: one
/// object of per-panel primitives.
fn as_primitives_of_one_mesh(glb: &[u8]) -> Vec<u8> {
    let json_length = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_length]).expect("GLB JSON");
    let primitives: Vec<serde_json::Value> = json["meshes"].as_array().unwrap().iter().map(|m| m["primitives"][0].clone()).collect();
    json["meshes"][0]["primitives"] = primitives.into();
    let first_node = json["nodes"].as_array().unwrap().iter().position(|n| n["mesh"] == 0).unwrap();
    json["scenes"][0]["nodes"] = serde_json::json!([first_node]);
    let mut text = serde_json::to_vec(&json).unwrap();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let bin = &glb[20 + json_length..];
    let mut out = Vec::new();
    out.extend_from_slice(&glb[0..8]);
    out.extend_from_slice(&((12 + 8 + text.len() + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(bin);
    out
}

/// Every output vertex of the job, in reading order, over all garment objects.
fn output_positions(glb: &[u8]) -> Vec<Vec3> {
    read_gltf(glb).expect("the output reads").meshes.iter().flat_map(|m| m.mesh.positions.clone()).collect()
}

/// The dress exported one object per panel, or as one object of per-panel primitives, with
/// its patterns in centimetres: read as the one sewn dress it is. Its seams stay closed on
/// the target, the result is the dress's own, every panel grades from its source pattern,
/// and the graded file keeps one object per panel with its name and material. (Read as
/// separate garments, the panels moved apart and the seams opened by centimetres.)
#[test]
fn a_dress_exported_one_object_or_primitive_per_panel_is_sewn_into_one_garment() {
    let whole = job(&read("garments", "dress"));
    let whole_positions = output_positions(&whole.glb);
    let (objects, original_of, panel_count) = garment_per_panel("dress");
    let primitives = as_primitives_of_one_mesh(&objects);
    assert_eq!(read_gltf(&primitives).unwrap().meshes.len(), 1, "the fixture is one object");
    assert!(panel_count >= 10, "the dress has {panel_count} panels");
    let source = read_gltf(&read("garments", "dress")).unwrap().meshes[0].mesh.positions.clone();
    for (what, glb, objects_out) in [("objects", &objects, panel_count), ("primitives", &primitives, 1)] {
        let out = job(glb);
        let report = &out.report;
        assert_eq!(report.garments.len(), 1, "{what}: one garment, {:?}", report.garments.iter().map(|g| &g.name).collect::<Vec<_>>());
        let garment = &report.garments[0];
        if objects_out > 1 {
            assert_eq!(garment.name, "dress-panel");
            assert_eq!(garment.parts.as_ref().map(Vec::len), Some(panel_count), "{what}: the parts are reported");
            assert!(report.warnings.iter().any(|w| w.contains(&format!("sewn from {panel_count} objects"))), "{:?}", report.warnings);
        }
        let written = read_gltf(&out.glb).unwrap();
        assert_eq!(written.meshes.len(), objects_out, "{what}: the graded file keeps the objects");
        assert_eq!(written.meshes[0].material.as_deref(), Some("fabric-0"));
        let positions = output_positions(&out.glb);
        // Seams: the written copies of one source point stay together.
        let mut worst_seam = 0.0f32;
        let mut first_at: std::collections::HashMap<[u32; 3], usize> = std::collections::HashMap::new();
        for (i, &o) in original_of.iter().enumerate() {
            let key = source[o].to_array().map(f32::to_bits);
            let first = *first_at.entry(key).or_insert(i);
            worst_seam = worst_seam.max(positions[first].distance(positions[i]));
        }
        assert!(worst_seam < 1e-5, "{what}: a seam opened by {:.3} mm", worst_seam * 1000.0);
        // The result is the dress's own, vertex for vertex.
        let worst = original_of.iter().enumerate().map(|(i, &o)| positions[i].distance(whole_positions[o])).fold(0.0f32, f32::max);
        assert!(worst < 2e-3, "{what}: {:.2} mm from the dress transferred as one object", worst * 1000.0);
        let (m, w) = (&garment.metrics, &whole.report.garments[0].metrics);
        assert_eq!((m.penetrating_vertices, m.intersecting_edges), (0, 0), "{what}");
        assert!((m.normal_deviation_deg.mean - w.normal_deviation_deg.mean).abs() < 0.05, "{what}: {} against {}", m.normal_deviation_deg.mean, w.normal_deviation_deg.mean);
        let patterns = garment.patterns.as_ref().expect("patterns");
        assert!(patterns.panels.iter().all(|p| p.relative_to_source), "{what}: every panel graded from its source pattern");
        assert!(patterns.seam_length_mismatch_mm_max < 1.0, "{what}: seams {} mm", patterns.seam_length_mismatch_mm_max);
    }
}

/// A shipped garment drawn in towards the source body's vertical axis by `factor` (as a
/// clothes library's proxy fitting leaves it: skin poking through where it is tight).
fn garment_drawn_in(stem: &str, factor: f32) -> Vec<u8> {
    let scene = read_gltf(&read("garments", stem)).expect("the shipped garment reads");
    let meshes = scene
        .meshes
        .iter()
        .map(|m| {
            let centre = m.mesh.positions.iter().copied().sum::<Vec3>() / m.mesh.positions.len() as f32;
            cloth(&m.name, m.mesh.positions.iter().map(|p| Vec3::new(centre.x + (p.x - centre.x) * factor, p.y, centre.z + (p.z - centre.z) * factor)).collect(), m.uv.clone(), m.mesh.triangles.clone(), &m.material.clone().unwrap_or_default(), m.extras.clone())
        })
        .collect();
    write_glb(&GlbScene { name: stem.into(), meshes, ..GlbScene::default() }).expect("written")
}

/// A garment that starts partly inside the source body is made intersection-free on the
/// source first, with a warning that says how much moved, and comes out with no vertex
/// inside the target and no edge through it; the clean garment gets no such warning.
#[test]
fn a_garment_that_starts_inside_the_source_is_settled_on_it_first() {
    let source = regrade_formats::read_character(&read("characters", "woman")).unwrap();
    let bvh = regrade_core::spatial::Bvh::new(source.character.body.positions.iter().map(|p| p.as_dvec3()).collect(), source.character.body.triangles.clone());
    let drawn_in = garment_drawn_in("t-shirt", 0.94);
    let positions: Vec<Vec3> = read_gltf(&drawn_in).unwrap().meshes.iter().flat_map(|m| m.mesh.positions.clone()).collect();
    let inside = positions.iter().filter(|p| bvh.contains(p.as_dvec3())).count();
    assert!(inside > 50 && 2 * inside < positions.len(), "the fixture starts with {inside} of {} vertices inside", positions.len());
    let out = job(&drawn_in);
    let warning = out.report.warnings.iter().find(|w| w.contains("started inside the source body")).unwrap_or_else(|| panic!("{:?}", out.report.warnings));
    eprintln!("{inside} inside at the start; {warning}");
    assert!(warning.contains("intersection-free on the source") && !warning.contains("still inside"), "{warning}");
    for g in &out.report.garments {
        assert_eq!((g.metrics.penetrating_vertices, g.metrics.intersecting_edges), (0, 0), "{}", g.name);
        eprintln!("{}: {:.2}°, folds {}", g.name, g.metrics.normal_deviation_deg.mean, g.metrics.folded_edges);
        assert!(g.metrics.normal_deviation_deg.mean < 15.0, "{}: {}°", g.name, g.metrics.normal_deviation_deg.mean);
    }
    let clean = job(&read("garments", "t-shirt"));
    assert!(clean.report.warnings.iter().all(|w| !w.contains("started inside")), "{:?}", clean.report.warnings);
}

/// A shipped garment whose texture coordinates are a texture atlas, as game assets come:
/// every panel's pattern scaled into its own cell of a grid in [0, 1]², every other one
/// mirrored; with `squash`, the first panel also squashed to half its width (then it is no
/// sewing pattern of its panel); every other panel's drawing stretched `stretch` times across
/// (an atlas drawn without regard to lengths: the two sides of its seams then differ). Returns
/// the file and the atlas coordinates.
fn garment_as_atlas(stem: &str, squash: bool, stretch: f32) -> (Vec<u8>, Vec<Vec2>) {
    let scene = read_gltf(&read("garments", stem)).expect("the shipped garment reads");
    let m = &scene.meshes[0];
    let uv = m.uv.as_ref().expect("patterns");
    let panels = panels(&m.mesh);
    let cells = (panels.len() as f32).sqrt().ceil();
    let mut atlas = uv.clone();
    for (p, triangles) in panels.iter().enumerate() {
        let vertices: std::collections::BTreeSet<u32> = triangles.iter().flat_map(|&t| m.mesh.triangles[t]).collect();
        let (lo, hi) = vertices.iter().fold((Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)), |(lo, hi), &v| (lo.min(uv[v as usize]), hi.max(uv[v as usize])));
        let fit = 0.9 / cells / (hi - lo).max_element();
        let corner = Vec2::new((p as f32 % cells).floor(), (p as f32 / cells).floor()) / cells;
        for &v in &vertices {
            let mut t = (uv[v as usize] - lo) * fit;
            if p % 2 == 1 {
                t.x = 0.9 / cells - t.x;
            }
            if squash && p == 0 {
                t.x *= 0.5;
            }
            if p % 2 == 0 {
                t.x *= stretch;
            }
            atlas[v as usize] = corner + t;
        }
    }
    let meshes = vec![cloth(&m.name, m.mesh.positions.clone(), Some(atlas.clone()), m.mesh.triangles.clone(), "atlas", m.extras.clone())];
    (write_glb(&GlbScene { name: stem.into(), meshes, ..GlbScene::default() }).expect("written"), atlas)
}

/// A garment whose texture coordinates are a texture atlas keeps them (they map its texture),
/// and its patterns are graded from its UV islands brought to true scale, as from its own
/// patterns; an island that is no sewing pattern of its panel gets no pattern, and the
/// warning says so. (Replaced by flattened patterns, the texture would no longer map.)
#[test]
fn a_texture_atlas_is_kept_and_its_islands_graded_as_patterns() {
    let metres = job(&read("garments", "a-line-skirt"));
    let reference = metres.report.garments[0].patterns.as_ref().expect("patterns");
    let panel_count = reference.panels.len();
    for squash in [false, true] {
        let (glb, atlas) = garment_as_atlas("a-line-skirt", squash, 1.0);
        let out = job(&glb);
        let warning = out.report.warnings.iter().find(|w| w.contains("texture atlas")).unwrap_or_else(|| panic!("{:?}", out.report.warnings));
        let graded = if squash { panel_count - 1 } else { panel_count };
        assert!(warning.contains(&format!("{graded} of its {panel_count} UV islands")), "{warning}");
        assert_eq!(texture_coordinates(&out.glb), atlas, "squash {squash}: the atlas is written back as it was");
        let patterns = out.report.garments[0].patterns.as_ref().expect("patterns");
        assert_eq!(patterns.panels.iter().filter(|p| p.relative_to_source).count(), graded, "squash {squash}");
        let svg = out.svg.as_ref().expect("svg");
        assert_eq!(svg.matches("data-panel=").count(), graded, "squash {squash}: panels in the SVG");
        if !squash {
            assert!((patterns.l2_stretch_max - reference.l2_stretch_max).abs() < 1e-3, "{} against {}", patterns.l2_stretch_max, reference.l2_stretch_max);
            assert!(patterns.seam_length_mismatch_mm_max < 1.0, "seams {} mm (from the patterns {} mm)", patterns.seam_length_mismatch_mm_max, reference.seam_length_mismatch_mm_max);
            for (a, b) in patterns.panels.iter().zip(&reference.panels) {
                assert!((a.area_m2 - b.area_m2).abs() < 1e-3 * b.area_m2, "panel {}: {} m² against {} m²", a.index, a.area_m2, b.area_m2);
            }
        }
    }
}

/// A texture atlas drawn without regard to lengths (every other island 8 % wider than its
/// panel): its islands still count as patterns of their panels, and the graded patterns' seams
/// match, held at the garment's own lengths (at the islands' ratios the two sides of a seam
/// would differ by several millimetres).
#[test]
fn the_seams_of_patterns_graded_from_an_atlas_match() {
    let (glb, _) = garment_as_atlas("a-line-skirt", false, 1.08);
    let out = job(&glb);
    let patterns = out.report.garments[0].patterns.as_ref().expect("patterns");
    assert_eq!(patterns.panels.iter().filter(|p| p.relative_to_source).count(), patterns.panels.len());
    assert!(patterns.seam_length_mismatch_mm_max < 1.0, "seams {} mm apart", patterns.seam_length_mismatch_mm_max);
    assert!(patterns.l2_stretch_max < 1.01, "L² {}", patterns.l2_stretch_max);
}

/// A double-sided garment as game assets come: every triangle twice, the back copy on its own
/// vertices (coincident with the front's) and wound the other way. It is read as the one
/// surface it is: the back copies are dropped with a warning, and the result is the
/// single-sided garment's, vertex for vertex (the back vertices follow their front twins).
#[test]
fn a_double_sided_garment_is_transferred_as_its_one_surface() {
    let scene = read_gltf(&read("garments", "a-line-skirt")).expect("the shipped garment reads");
    let m = &scene.meshes[0];
    let n = m.mesh.positions.len() as u32;
    let mut positions = m.mesh.positions.clone();
    positions.extend_from_slice(&m.mesh.positions);
    let mut triangles = m.mesh.triangles.clone();
    triangles.extend(m.mesh.triangles.iter().map(|t| [t[0] + n, t[2] + n, t[1] + n]));
    let uv = m.uv.as_ref().map(|uv| [uv.as_slice(), uv.as_slice()].concat());
    let glb = write_glb(&GlbScene {
        name: "double-sided".into(),
        meshes: vec![cloth(&m.name, positions, uv, triangles, "cloth", m.extras.clone())],
        ..GlbScene::default()
    })
    .expect("written");
    let single = job(&read("garments", "a-line-skirt"));
    let double = job(&glb);
    assert!(double.report.warnings.iter().any(|w| w.contains(&format!("{} duplicate triangles", m.mesh.triangles.len()))), "{:?}", double.report.warnings);
    let (s, d) = (&single.garments[0].positions, &double.garments[0].positions);
    assert_eq!(d.len(), 2 * s.len());
    let worst = (0..d.len()).map(|i| d[i].distance(s[i % s.len()])).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "{:.3} mm from the single-sided result", worst * 1000.0);
    let (ms, md) = (&single.report.garments[0].metrics, &double.report.garments[0].metrics);
    assert!((ms.normal_deviation_deg.mean - md.normal_deviation_deg.mean).abs() < 0.01);
    assert_eq!((md.penetrating_vertices, md.intersecting_edges), (0, 0));
}

/// The a-line skirt with the triangles `turn` picks wound the other way.
fn skirt_wound(turn: impl Fn(usize) -> bool) -> Vec<u8> {
    let scene = read_gltf(&read("garments", "a-line-skirt")).expect("the shipped garment reads");
    let meshes = scene
        .meshes
        .iter()
        .map(|m| {
            let triangles = m.mesh.triangles.iter().enumerate().map(|(i, t)| if turn(i) { [t[0], t[2], t[1]] } else { *t }).collect();
            cloth(&m.name, m.mesh.positions.clone(), m.uv.clone(), triangles, &m.material.clone().unwrap_or_default(), m.extras.clone())
        })
        .collect();
    write_glb(&GlbScene { name: "rewound".into(), meshes, ..GlbScene::default() }).expect("written")
}

/// A garment wound inward (its triangles' normals towards the body, as some exporters write
/// them), or with a third of its triangles wound against their neighbours (faces reversed in
/// part), is the same garment: the same graded positions, patterns and measures as the one
/// wound outward; the second says it turned them over.
#[test]
fn a_garment_wound_inward_or_in_part_is_transferred_as_the_same_garment() {
    let outward = job(&read("garments", "a-line-skirt"));
    for (what, glb) in [("inward", skirt_wound(|_| true)), ("in part", skirt_wound(|i| i % 3 == 1))] {
        let rewound = job(&glb);
        let (a, b) = (&outward.garments[0].positions, &rewound.garments[0].positions);
        assert_eq!(a.len(), b.len());
        let worst = a.iter().zip(b).map(|(p, q)| p.distance(*q)).fold(0.0f32, f32::max);
        assert!(worst < 1e-4, "{what}: {:.3} mm from the outward-wound result", worst * 1000.0);
        let (ua, ub) = (texture_coordinates(&outward.glb), texture_coordinates(&rewound.glb));
        let worst_uv = ua.iter().zip(&ub).map(|(p, q)| p.distance(*q)).fold(0.0f32, f32::max);
        assert!(worst_uv < 1e-4, "{what}: graded patterns {:.3} mm apart", worst_uv * 1000.0);
        let (ma, mb) = (&outward.report.garments[0].metrics, &rewound.report.garments[0].metrics);
        assert!((ma.normal_deviation_deg.mean - mb.normal_deviation_deg.mean).abs() < 0.01, "{what}");
        assert_eq!((mb.penetrating_vertices, mb.intersecting_edges, mb.body_edges_through), (0, 0, 0), "{what}");
        assert_eq!(ma.folded_edges, mb.folded_edges, "{what}");
        let said = rewound.report.warnings.iter().any(|w| w.contains("turned over") && w.contains("wound against their neighbours"));
        assert_eq!(said, what == "in part", "{what}: {:?}", rewound.report.warnings);
    }
}

/// Texture coordinates written with v flipped (v → 1 − v, the other convention for where v
/// starts): the patterns grade from the source pattern as they are and come back in that
/// convention, the mirror image of the ones graded from the file as written.
#[test]
fn patterns_written_with_v_flipped_grade_as_their_mirror_image() {
    let scene = read_gltf(&read("garments", "a-line-skirt")).expect("the shipped garment reads");
    let meshes = scene
        .meshes
        .iter()
        .map(|m| {
            let uv = m.uv.as_ref().map(|uv| uv.iter().map(|t| Vec2::new(t.x, 1.0 - t.y)).collect());
            cloth(&m.name, m.mesh.positions.clone(), uv, m.mesh.triangles.clone(), &m.material.clone().unwrap_or_default(), m.extras.clone())
        })
        .collect();
    let flipped = write_glb(&GlbScene { name: "v-flipped".into(), meshes, ..GlbScene::default() }).expect("written");
    let (plain, flipped) = (job(&read("garments", "a-line-skirt")), job(&flipped));
    let (ua, ub) = (texture_coordinates(&plain.glb), texture_coordinates(&flipped.glb));
    let worst = ua.iter().zip(&ub).map(|(p, q)| Vec2::new(p.x, 1.0 - p.y).distance(*q)).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "{:.3} mm from the mirror image", worst * 1000.0);
    let graded = |o: &JobOutput| o.report.garments[0].patterns.as_ref().map(|p| (p.pieces, p.panels.iter().filter(|q| q.relative_to_source).count()));
    assert_eq!(graded(&flipped), graded(&plain));
}

/// A garment written without indices (three vertices of its own per triangle corner, as some
/// exporters write a mesh) grades as the same garment: its panels are the ones its pattern
/// coordinates draw, not one per triangle, and every corner gets the indexed garment's graded
/// position and pattern, and the patterns drawing is the same within 0.05 mm (the flattening
/// stops at its tolerance, where the order of its vertices can move the last digit).
#[test]
fn a_garment_written_without_indices_grades_as_the_same_patterns() {
    let scene = read_gltf(&read("garments", "a-line-skirt")).expect("the shipped garment reads");
    let m = &scene.meshes[0];
    let corners: Vec<u32> = m.mesh.triangles.iter().flatten().copied().collect();
    let positions = corners.iter().map(|&v| m.mesh.positions[v as usize]).collect();
    let uv = m.uv.as_ref().map(|uv| corners.iter().map(|&v| uv[v as usize]).collect());
    let triangles = (0..m.mesh.triangles.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let glb = write_glb(&GlbScene {
        name: "unindexed".into(),
        meshes: vec![cloth(&m.name, positions, uv, triangles, &m.material.clone().unwrap_or_default(), m.extras.clone())],
        ..GlbScene::default()
    })
    .expect("written");
    let (indexed, unindexed) = (job(&read("garments", "a-line-skirt")), job(&glb));
    let (a, b) = (&indexed.garments[0].positions, &unindexed.garments[0].positions);
    assert_eq!(b.len(), corners.len());
    let worst = corners.iter().zip(b).map(|(&v, q)| a[v as usize].distance(*q)).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "{:.3} mm from the indexed result", worst * 1000.0);
    let (ua, ub) = (texture_coordinates(&indexed.glb), texture_coordinates(&unindexed.glb));
    let worst_uv = corners.iter().zip(&ub).map(|(&v, q)| ua[v as usize].distance(*q)).fold(0.0f32, f32::max);
    assert!(worst_uv < 1e-4, "graded patterns {:.3} mm apart", worst_uv * 1000.0);
    let pieces = |o: &JobOutput| o.report.garments[0].patterns.as_ref().map(|p| p.pieces);
    assert_eq!(pieces(&unindexed), pieces(&indexed));
    let (drawn, expected) = (unindexed.svg.as_deref().expect("an SVG"), indexed.svg.as_deref().expect("an SVG"));
    let gap = drawing_gap(drawn, expected).expect("the same patterns drawing: the same elements in the same order");
    assert!(gap <= 0.05, "the patterns drawings {gap:.2} mm apart");
}

/// The largest difference between the numbers of two SVG texts (mm) when everything else in
/// them is the same; `None` when it is not (or the numbers differ in count).
fn drawing_gap(a: &str, b: &str) -> Option<f64> {
    fn tokens(text: &str) -> (Vec<f64>, String) {
        let (mut numbers, mut rest, mut current) = (Vec::new(), String::new(), String::new());
        for ch in text.chars().chain(std::iter::once(' ')) {
            if ch.is_ascii_digit() || ch == '.' || (ch == '-' && current.is_empty()) {
                current.push(ch);
                continue;
            }
            match current.parse::<f64>() {
                Ok(x) if current != "-" && current != "." => {
                    numbers.push(x);
                    rest.push('#');
                }
                _ => rest.push_str(&current),
            }
            current.clear();
            rest.push(ch);
        }
        (numbers, rest)
    }
    let ((na, ra), (nb, rb)) = (tokens(a), tokens(b));
    (ra == rb && na.len() == nb.len()).then(|| na.iter().zip(&nb).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max))
}

/// A closed sphere of `radius` around `centre`, outward wound (a button).
fn button(centre: Vec3, radius: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (segments, rings) = (12u32, 8u32);
    let mut positions = vec![centre - Vec3::Y * radius];
    for i in 1..rings {
        let phi = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..segments {
            let theta = std::f32::consts::TAU * j as f32 / segments as f32;
            positions.push(centre + radius * Vec3::new(phi.sin() * theta.cos(), -phi.cos(), phi.sin() * theta.sin()));
        }
    }
    positions.push(centre + Vec3::Y * radius);
    let ring = |i: u32, j: u32| 1 + (i - 1) * segments + j % segments;
    let top = positions.len() as u32 - 1;
    let mut triangles = Vec::new();
    for j in 0..segments {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
        triangles.push([top, ring(rings - 1, j + 1), ring(rings - 1, j)]);
        for i in 1..rings - 1 {
            triangles.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    (positions, triangles)
}

/// Small parts attached to a garment (buttons on a dress front, separate closed objects)
/// travel with it: each button is its own outer layer, ends outside the body and in front of
/// the dress, and stays on the dress (its centre within 1 cm of where the dress surface moved).
#[test]
fn buttons_on_a_dress_stay_on_it() {
    let dress = read_gltf(&read("garments", "dress")).expect("the shipped dress reads");
    let d = &dress.meshes[0];
    // Three dress vertices down the front of the bodice: the most forward at three heights.
    let (low, high) = d.mesh.positions.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), p| (l.min(p.y), h.max(p.y)));
    let anchors: Vec<usize> = [0.75, 0.82, 0.9]
        .iter()
        .map(|f| {
            let y = low + f * (high - low);
            (0..d.mesh.positions.len()).filter(|&v| (d.mesh.positions[v].y - y).abs() < 0.01 && d.mesh.positions[v].x.abs() < 0.03).max_by(|&a, &b| d.mesh.positions[a].z.total_cmp(&d.mesh.positions[b].z)).expect("a front vertex")
        })
        .collect();
    let mut meshes = vec![cloth("dress", d.mesh.positions.clone(), d.uv.clone(), d.mesh.triangles.clone(), "cloth", None)];
    for (k, &v) in anchors.iter().enumerate() {
        let (positions, triangles) = button(d.mesh.positions[v] + Vec3::Z * 0.006, 0.005);
        meshes.push(cloth(&format!("button-{k}"), positions, None, triangles, "horn", None));
    }
    let glb = write_glb(&GlbScene { name: "dress with buttons".into(), meshes, ..GlbScene::default() }).expect("written");
    let out = job(&glb);
    let names: Vec<&str> = out.report.garments.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names[0], "dress", "the dress is the inner layer: {names:?}");
    assert_eq!(names.len(), 4);
    for g in &out.report.garments {
        assert_eq!((g.metrics.penetrating_vertices, g.metrics.behind_inner_layer_vertices), (0, 0), "{}", g.name);
    }
    let dress_after = &out.garments[0].positions;
    for (k, &v) in anchors.iter().enumerate() {
        let b = out.garments.iter().find(|g| g.name == format!("button-{k}")).expect("the button");
        let centre = b.positions.iter().copied().sum::<Vec3>() / b.positions.len() as f32;
        let gap = centre.distance(dress_after[v]);
        eprintln!("button {k}: {:.1} mm from its dress vertex", gap * 1000.0);
        assert!(gap < 0.016, "button {k} is {:.1} mm from its place on the dress", gap * 1000.0);
    }
}

/// A result that is not intersection-free says so: proportional scaling alone (no collision
/// handling) leaves the dress inside the fat man and the report's warnings name the counts.
/// With the contact loop stopped before its first step, the last resort moves the garment out
/// and says so; with the defaults it is clear and neither warning is given.
#[test]
fn a_result_that_is_not_intersection_free_says_so() {
    let (source, target, garment) = (read("characters", "woman"), read("characters", "fat-man"), read("garments", "dress"));
    let run = |options: serde_json::Value| {
        let options = JobOptions::from_json(&options).expect("options");
        run_job(&JobInput { source: &source, target: &target, garments: &[&garment] }, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs")
    };
    let off = run(serde_json::json!({ "baselines": false, "patterns": false, "method": "proportional" }));
    let m = &off.report.garments[0].metrics;
    assert!(m.penetrating_vertices > 0, "the fixture needs collisions");
    let warning = off.report.warnings.iter().find(|w| w.contains("is not intersection-free")).unwrap_or_else(|| panic!("{:?}", off.report.warnings));
    assert!(warning.contains(&format!("{} vertices inside the target body", m.penetrating_vertices)), "{warning}");
    let stopped = run(serde_json::json!({ "baselines": false, "patterns": false, "max_collision_steps": 0 }));
    let g = &stopped.report.garments[0];
    assert_eq!((g.metrics.penetrating_vertices, g.metrics.intersecting_edges), (0, 0));
    assert!(g.collisions_projected > 0);
    let warning = stopped.report.warnings.iter().find(|w| w.contains("as a last resort")).unwrap_or_else(|| panic!("{:?}", stopped.report.warnings));
    assert!(warning.contains(&format!("{} vertices were moved", g.collisions_projected)), "{warning}");
    let on = run(serde_json::json!({ "baselines": false, "patterns": false }));
    assert_eq!(on.report.garments[0].metrics.penetrating_vertices, 0);
    assert_eq!(on.report.garments[0].collisions_projected, 0);
    assert!(on.report.warnings.iter().all(|w| !w.contains("intersection-free") && !w.contains("last resort")), "{:?}", on.report.warnings);
}

/// A garment thickened in a modelling tool: the a-line skirt and an inner copy of it 3 mm
/// behind, wound the other way (a solidified shell without its rim), onto the fat man. The
/// collision handling pushes the inner sheet out of his belly; the outer sheet stays in front
/// of it everywhere (by at least 1 mm along its normal), and nothing is inside him.
#[test]
fn the_inner_sheet_of_a_thickened_garment_stays_behind_the_outer_one() {
    let scene = read_gltf(&read("garments", "a-line-skirt")).expect("the shipped garment reads");
    let m = &scene.meshes[0];
    let welded = regrade_core::mesh::weld(&m.mesh, None, 1e-6);
    let p64 = |p: &[Vec3]| p.iter().map(|q| q.as_dvec3()).collect::<Vec<_>>();
    let normals = regrade_core::mesh::vertex_normals(&p64(&welded.mesh.positions), &welded.mesh.triangles, glam::DVec3::Y);
    let n = m.mesh.positions.len() as u32;
    let mut positions = m.mesh.positions.clone();
    positions.extend(m.mesh.positions.iter().zip(&welded.welded_from).map(|(p, &w)| *p - normals[w as usize].as_vec3() * 0.003));
    let mut triangles = m.mesh.triangles.clone();
    triangles.extend(m.mesh.triangles.iter().map(|t| [t[0] + n, t[2] + n, t[1] + n]));
    let uv = m.uv.as_ref().map(|uv| [uv.as_slice(), uv.as_slice()].concat());
    let glb = write_glb(&GlbScene { name: "thickened".into(), meshes: vec![cloth(&m.name, positions, uv, triangles.clone(), "cloth", m.extras.clone())], ..GlbScene::default() })
        .expect("written");
    let (source, target) = (read("characters", "woman"), read("characters", "fat-man"));
    let options = JobOptions::from_json(&serde_json::json!({ "baselines": false, "patterns": false })).expect("options");
    let out = run_job(&JobInput { source: &source, target: &target, garments: &[&glb] }, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs");
    let x = &out.garments[0].positions;
    let result = TriMesh::new(x.clone(), triangles[..m.mesh.triangles.len()].to_vec());
    let welded = regrade_core::mesh::weld(&result, None, 1e-6);
    let normals = regrade_core::mesh::vertex_normals(&p64(&welded.mesh.positions), &welded.mesh.triangles, glam::DVec3::Y);
    let gap = |v: usize| (x[v] - x[v + n as usize]).dot(normals[welded.welded_from[v] as usize].as_vec3());
    let closest = (0..n as usize).map(gap).fold(f32::INFINITY, f32::min);
    assert!(closest > 0.001, "the inner sheet comes within {:.2} mm of the outer one (negative: in front of it)", closest * 1000.0);
    let metrics = &out.report.garments[0].metrics;
    assert_eq!((metrics.penetrating_vertices, metrics.intersecting_edges), (0, 0));
}
