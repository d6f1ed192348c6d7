//! Regrade's wardrobe: plausible source garments modelled on the shipped source woman
//! (public/characters/woman.glb), with their sewing patterns, for the transfer demos
//! (Brouet et al. 2012: Fig. 3 A-line skirt, Fig. 12/13 dress, Fig. 5/7 tunic, Table 1
//! trousers, Fig. 8 overall, Fig. 10 layered and three-layer ruffled skirts).
//!
//! Regenerate (deterministic, byte-identical output; about 3 s):
//!
//! ```text
//! cargo run --release -p regrade-assets --bin wardrobe -- --body public/characters/woman.glb --out public/garments
//! ```
//!
//! Pipeline per layer: horizontal convex body sections read as radial functions around a
//! vertical axis (`section`) → the design's ease and flare profile (`profile`) on a
//! rows × angles grid (`tube`), pushed out to a clearance with exact closest points and
//! winding numbers → panels cut at the seam angles and rows (`panels`, `seams`); shoulder
//! straps in vertical planes over the shoulders (`tunic`, `strap`), trouser legs lofted
//! from a crotch curve (`trousers`), sleeves lofted along the arm (`sleeve`) → each panel
//! flattened with LSCM + ARAP at true scale, boundary edges held near their 3D length,
//! grain line vertical (`flatten`) → GLB with u32 indices and extras (`glb`, `output`),
//! and `index.json` listing the garments for the manifest. The verification of every
//! shipped file lives in `crates/assets/tests/wardrobe.rs`.

#[path = "wardrobe/body.rs"]
mod body;
#[path = "wardrobe/develop.rs"]
mod develop;
#[path = "wardrobe/error.rs"]
mod error;
#[path = "wardrobe/flatten.rs"]
mod flatten;
#[path = "wardrobe/garments.rs"]
mod garments;
#[path = "wardrobe/output.rs"]
mod output;
#[path = "wardrobe/panels.rs"]
mod panels;
#[path = "wardrobe/profile.rs"]
mod profile;
#[path = "wardrobe/section.rs"]
mod section;
#[path = "wardrobe/seams.rs"]
mod seams;
#[path = "wardrobe/tunic.rs"]
mod tunic;
#[path = "wardrobe/sleeve.rs"]
mod sleeve;
#[path = "wardrobe/strap.rs"]
mod strap;
#[path = "wardrobe/trousers.rs"]
mod trousers;
#[path = "wardrobe/tube.rs"]
mod tube;

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;

use error::WardrobeError;

struct Arguments {
    body: PathBuf,
    out: PathBuf,
    /// `--dress-density D…`: only the dress, at each D times the shipped linear density, as
    /// `dress-<triangles>.glb` (for the scaling benchmark; the manifest is not touched).
    dress_densities: Vec<f64>,
}

const USAGE: &str = "usage: wardrobe --body woman.glb --out dir [--dress-density D,…]";

fn arguments() -> Result<Arguments, WardrobeError> {
    let mut body = None;
    let mut out = None;
    let mut dress_densities = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--body" => body = args.next().map(PathBuf::from),
            "--out" => out = args.next().map(PathBuf::from),
            "--dress-density" => {
                let list = args.next().unwrap_or_default();
                for d in list.split(',') {
                    match d.parse::<f64>() {
                        Ok(d) if d > 0.0 => dress_densities.push(d),
                        _ => return Err(WardrobeError::Arguments(format!("--dress-density: {d:?} is no positive number; {USAGE}"))),
                    }
                }
            }
            other => return Err(WardrobeError::Arguments(format!("unknown argument {other}; {USAGE}"))),
        }
    }
    Ok(Arguments {
        body: body.ok_or_else(|| WardrobeError::Arguments("--body is required".into()))?,
        out: out.ok_or_else(|| WardrobeError::Arguments("--out is required".into()))?,
        dress_densities,
    })
}

/// One garment as its `.glb`, with its triangle and vertex counts.
fn garment_glb(garment: &garments::Garment) -> Result<(Vec<u8>, usize, usize), WardrobeError> {
    let mut meshes = Vec::new();
    let (mut triangles, mut vertices) = (0, 0);
    for (k, layer) in garment.layers.iter().enumerate() {
        let mut mesh = panels::cut(&layer.tube, &layer.cuts);
        for extra in &layer.extra_panels {
            mesh.push_grid(extra);
        }
        for (name, grids) in &layer.joined_panels {
            mesh.push_joined(name, grids);
        }
        let flat = flatten::flatten(&mesh)?;
        for ((name, _, _), s) in mesh.panels.iter().zip(&flat.stretch) {
            eprintln!("{} {}: L2 {:.5} normalised {:.5} flipped {}", layer.name, name, s.l2, s.l2_normalised, s.flipped);
        }
        triangles += mesh.triangles.len();
        vertices += mesh.positions.len();
        meshes.push(output::layer_mesh(garment, k, layer, &mesh, &flat));
    }
    Ok((output::write(garment, meshes)?, triangles, vertices))
}

fn run() -> Result<(), WardrobeError> {
    let args = arguments()?;
    let io = |path: &std::path::Path| { let p = path.display().to_string(); move |source| WardrobeError::Io { path: p, source } };
    let bytes = std::fs::read(&args.body).map_err(io(&args.body))?;
    let body = body::Body::from_glb(&bytes)?;
    std::fs::create_dir_all(&args.out).map_err(io(&args.out))?;
    if !args.dress_densities.is_empty() {
        for &density in &args.dress_densities {
            let (glb, triangles, _) = garment_glb(&garments::dress_at_density(&body, density)?)?;
            let path = args.out.join(format!("dress-{triangles}.glb"));
            std::fs::write(&path, &glb).map_err(io(&path))?;
            eprintln!("wrote {} ({triangles} triangles)", path.display());
        }
        return Ok(());
    }
    let builders: [fn(&body::Body) -> Result<garments::Garment, WardrobeError>; 8] = [
        garments::a_line_skirt,
        garments::dress,
        tunic::tunic,
        tunic::t_shirt,
        trousers::trousers,
        trousers::overall,
        garments::layered_skirts,
        garments::flamenco,
    ];
    let mut index = Vec::new();
    for build in builders {
        let garment = build(&body)?;
        let (glb, triangles, vertices) = garment_glb(&garment)?;
        let file = format!("{}.glb", garment.id);
        let path = args.out.join(&file);
        std::fs::write(&path, &glb).map_err(io(&path))?;
        eprintln!("wrote {} ({} bytes, {} triangles)", path.display(), glb.len(), triangles);
        index.push(json!({
            "id": garment.id,
            "name": garment.name,
            "file": format!("garments/{file}"),
            "character": "woman",
            "role": "source-garment",
            "layers": garment.layers.iter().map(|l| l.name.clone()).collect::<Vec<_>>(),
            "triangles": triangles,
            "vertices": vertices,
        }));
    }
    let path = args.out.join("index.json");
    let text = serde_json::to_string_pretty(&json!({ "garments": index }))? + "\n";
    std::fs::write(&path, text).map_err(io(&path))?;
    merge_into_manifest(&args.out, &index)
}

/// The demo garment the app opens on: the paper's Fig. 12 dress (fitted bodice, flared
/// skirt), which shows tight regions, loose regions and collisions in one transfer.
const DEMO_GARMENT: &str = "dress";

/// Writes the garment list into `manifest.json` beside the output folder (the one the app
/// and the tests read), when it exists: `regrade-assets` writes the characters and keeps
/// whatever `garments` the manifest has.
fn merge_into_manifest(out: &std::path::Path, index: &[serde_json::Value]) -> Result<(), WardrobeError> {
    let Some(path) = out.parent().map(|p| p.join("manifest.json")).filter(|p| p.exists()) else { return Ok(()) };
    let io = |source| WardrobeError::Io { path: path.display().to_string(), source };
    let bytes = std::fs::read(&path).map_err(io)?;
    let mut manifest: serde_json::Value = serde_json::from_slice(&bytes)?;
    let garments: Vec<serde_json::Value> = index
        .iter()
        .map(|g| {
            let mut g = g.clone();
            if g["id"] == DEMO_GARMENT {
                g["demo"] = json!(true);
            }
            g
        })
        .collect();
    manifest["garments"] = json!(garments);
    let text = serde_json::to_string_pretty(&manifest)? + "\n";
    std::fs::write(&path, text).map_err(io)
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
