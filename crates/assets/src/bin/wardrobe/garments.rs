//! The wardrobe's designs on the source woman: each garment is one or more layers, each
//! layer a tube (`profile`) cut into panels (`panels`) with its design numbers (hem height,
//! where it is worn tight and how tight), so the shipped file says what to verify.
//!
//! Angles: N columns around, column 0 = front centre, N/4 = her left side, N/2 = centre
//! back, 3N/4 = her right side.

use serde_json::{json, Value};

use crate::body::Body;
use crate::error::WardrobeError;
use crate::panels::PanelCut;
use crate::profile::{build, Profile, Ruffle};
use crate::seams::{derive, Seam};
use crate::tube::Tube;

pub struct Layer {
    pub name: String,
    pub tube: Tube,
    pub cuts: Vec<PanelCut>,
    pub seams: Vec<Seam>,
    pub material: (String, [f32; 4]),
    /// Panels beyond the tube's (straps over the shoulders).
    pub extra_panels: Vec<crate::panels::GridPanel>,
    /// Panels made of several grids joined without a seam (trouser legs and their tops).
    pub joined_panels: Vec<(String, Vec<crate::panels::GridPanel>)>,
    /// Design numbers: hem height, tight panels and their allowed skin offset.
    pub design: Value,
}

pub struct Garment {
    pub id: String,
    pub name: String,
    pub layers: Vec<Layer>,
}

fn cut(name: &str, columns: (usize, usize), rows: (usize, usize)) -> PanelCut {
    PanelCut { name: name.into(), first_column: columns.0, last_column: columns.1, first_row: rows.0, last_row: rows.1 }
}

/// Front (her right side → front → her left side), back-left and back-right column ranges.
fn front_back(n: usize) -> [(usize, usize); 3] {
    [(3 * n / 4, n + n / 4), (n / 4, n / 2), (n / 2, 3 * n / 4)]
}

/// A skirt with a waistband: front and two back panels (centre back seam), side seams.
#[allow(clippy::too_many_arguments)]
fn skirt_layer(
    body: &Body,
    id: &str,
    prefix: &str,
    hem: f64,
    flare_slope: f64,
    waist_ease: f64,
    inner: Option<(&Tube, f64)>,
    ruffle: Option<Ruffle>,
    columns: usize,
    step: f64,
    gores: usize,
    material: (&str, [f32; 4]),
) -> Result<Layer, WardrobeError> {
    let l = body.levels;
    let band_top = l.waist + 0.015;
    let band_bottom = l.waist - 0.025;
    let profile = Profile {
        breaks: vec![band_top, band_bottom, hem],
        step,
        columns,
        ease: vec![(band_top, waist_ease), (band_bottom, waist_ease), (l.hip, waist_ease + 0.005)],
        flare_from: l.hip,
        flare_slope,
        ruffle,
        clearance: 0.003,
    };
    let (tube, rows) = build(body, &profile, inner, id)?;
    let [front, back_left, back_right] = front_back(columns);
    let (band, last) = (rows[1], rows[2]);
    let p = |s: &str| format!("{prefix}{s}");
    let mut cuts = vec![cut(&p("waistband-front"), front, (0, band)), cut(&p("waistband-back"), (back_left.0, back_right.1), (0, band))];
    if gores <= 3 {
        cuts.push(cut(&p("front"), front, (band, last)));
        cuts.push(cut(&p("back-left"), back_left, (band, last)));
        cuts.push(cut(&p("back-right"), back_right, (band, last)));
    } else {
        // A gored skirt: `gores` equal panels (a multiple of 4, so side and centre seams exist).
        let width = columns / gores;
        for g in 0..gores {
            cuts.push(cut(&p(&format!("gore-{}", g + 1)), (g * width, (g + 1) * width), (band, last)));
        }
    }
    let seams = derive(&cuts, columns, &|_| "waistband seam".into());
    let design = json!({
        "hem_height_m": hem,
        "waist_height_m": l.waist,
        "tight": [{ "panels": [p("waistband-front"), p("waistband-back")], "max_offset_m": waist_ease + 0.009 }],
    });
    Ok(Layer { name: format!("{id}{}", if prefix.is_empty() { String::new() } else { format!("-{}", prefix.trim_end_matches('-')) }), tube, cuts, seams, material: (material.0.into(), material.1), extra_panels: Vec::new(), joined_panels: Vec::new(), design })
}

pub fn a_line_skirt(body: &Body) -> Result<Garment, WardrobeError> {
    let knee = body.levels.knee;
    let mut layer = skirt_layer(body, "a-line-skirt", "", knee, 0.16, 0.003, None, None, 128, 0.01, 3, ("denim blue", [0.16, 0.24, 0.45, 1.0]))?;
    layer.design["hem_reference"] = json!("knee");
    layer.design["hem_offset_from_reference_m"] = json!(0.0);
    Ok(Garment { id: "a-line-skirt".into(), name: "Knee-length A-line skirt".into(), layers: vec![layer] })
}

pub fn dress(body: &Body) -> Result<Garment, WardrobeError> {
    dress_at_density(body, 1.0)
}

/// The dress with `density` times its vertices per metre along and around it (the triangle
/// count goes with its square; columns a multiple of 16 for the panels).
pub fn dress_at_density(body: &Body, density: f64) -> Result<Garment, WardrobeError> {
    let l = body.levels;
    let n = ((128.0 * density / 16.0).round() as usize).max(1) * 16;
    let top = l.bust + 0.012;
    let hem = l.knee - 0.05;
    let ease = 0.004;
    let profile = Profile {
        breaks: vec![top, l.waist, hem],
        step: 0.012 / density,
        columns: n,
        ease: vec![(top, ease), (l.waist, ease), (l.hip, 0.012)],
        flare_from: l.hip,
        flare_slope: 0.32,
        ruffle: None,
        clearance: 0.003,
    };
    let (tube, rows) = build(body, &profile, None, "dress")?;
    let (waist, last) = (rows[1], rows[2]);
    // Bodice: a centre front panel and three front, four back panels a side, so every
    // panel is narrow enough over the bust and shoulder blades to lie flat (princess seams).
    let e = n / 16;
    let mut cuts = vec![cut("bodice-centre-front", (n - e, n + e), (0, waist))];
    for side in 0..2 {
        let label = if side == 0 { "left" } else { "right" };
        for k in 1..8 {
            let (a, b) = (k * e, (k + 1) * e);
            let columns = if side == 0 { (a, b) } else { (n - b, n - a) };
            let part = if k < 4 { format!("front-{k}") } else { format!("back-{}", k - 3) };
            cuts.push(cut(&format!("bodice-{label}-{part}"), columns, (0, waist)));
        }
    }
    let e = n / 8;
    cuts.extend([
        cut("skirt-front", (6 * e, n + 2 * e), (waist, last)),
        cut("skirt-back-left", (2 * e, 4 * e), (waist, last)),
        cut("skirt-back-right", (4 * e, 6 * e), (waist, last)),
    ]);
    let seams = derive(&cuts, n, &|_| "waist seam".into());
    let bodice: Vec<String> = cuts.iter().filter(|c| c.name.starts_with("bodice")).map(|c| c.name.clone()).collect();
    let design = json!({
        "hem_height_m": hem,
        "hem_reference": "knee",
        "hem_offset_from_reference_m": -0.05,
        "waist_height_m": l.waist,
        "neckline": "strapless",
        "tight": [
            { "panels": bodice, "height_range_m": [l.waist, l.waist + 0.06], "max_offset_m": 0.012 },
            { "panels": bodice, "max_offset_m": 0.03, "median_offset_max_m": ease + 0.004 },
        ],
    });
    let layer = Layer { name: "dress".into(), tube, cuts, seams, material: ("crimson crepe".into(), [0.55, 0.05, 0.08, 1.0]), extra_panels: Vec::new(), joined_panels: Vec::new(), design };
    Ok(Garment { id: "dress".into(), name: "Strapless dress: fitted bodice with princess seams, flared skirt".into(), layers: vec![layer] })
}

pub fn layered_skirts(body: &Body) -> Result<Garment, WardrobeError> {
    let l = body.levels;
    let mut under = skirt_layer(body, "layered-skirts", "underskirt-", l.knee - 0.12, 0.10, 0.003, None, None, 96, 0.013, 3, ("ivory cotton", [0.85, 0.82, 0.72, 1.0]))?;
    under.design["layer"] = json!(0);
    let mut over = skirt_layer(body, "layered-skirts", "overskirt-", l.knee + 0.08, 0.30, 0.010, Some((&under.tube, 0.006)), None, 96, 0.013, 3, ("olive linen", [0.33, 0.36, 0.18, 1.0]))?;
    over.design["layer"] = json!(1);
    Ok(Garment { id: "layered-skirts".into(), name: "Layered outfit: underskirt and shorter flared overskirt".into(), layers: vec![under, over] })
}

pub fn flamenco(body: &Body) -> Result<Garment, WardrobeError> {
    let hems = [0.12, 0.30, 0.48];
    let colours = [("flamenco red", [0.62, 0.04, 0.05, 1.0]), ("flamenco black", [0.05, 0.05, 0.06, 1.0]), ("flamenco red", [0.62, 0.04, 0.05, 1.0])];
    let mut layers: Vec<Layer> = Vec::new();
    for (k, (&hem, colour)) in hems.iter().zip(colours).enumerate() {
        let inner = layers.last().map(|layer: &Layer| (&layer.tube, 0.006));
        // Fitted to the top of its ruffle (a mermaid line), then a full, fluted ruffle.
        let ruffle = Some(Ruffle { amplitude: 0.03, flare: 0.35, waves: 16, from: hem + 0.13 });
        let prefix = format!("tier-{k}-");
        let mut layer = skirt_layer(body, "flamenco-skirt", &prefix, hem, 0.03, 0.003 + 0.007 * k as f64, inner, ruffle, 128, 0.03, 8, colour)?;
        layer.design["layer"] = json!(k);
        layer.design["ruffle_top_m"] = json!(hem + 0.13);
        layers.push(layer);
    }
    Ok(Garment { id: "flamenco-skirt".into(), name: "Three-layer ruffled flamenco skirt".into(), layers })
}
