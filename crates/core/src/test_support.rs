//! Synthetic characters and garments, for the tests and for a warm-up job (the wasm core runs one
//! so the browser has compiled its hot code before the first transfer).
//!
//! The body is a closed surface of revolution with elliptical cross-sections (front and back
//! half-depths differ, for bellies) whose radii follow a smooth profile of the height; the
//! legs are merged into one column (a "mermaid" body), which keeps the topology identical for
//! every parameter value, so the identity correspondence applies. The skeleton is a spine
//! chain, a leg chain down the axis and two shoulder bones (so joints are not collinear).
//! Garments: an A-line skirt (tight from the waist to the hips, flaring to above the knee)
//! and a tight hip band, both open tubes with a side seam (split UVs).

use glam::{DVec3, Vec2, Vec3};

use crate::character::{Character, Garment};
use crate::mesh::TriMesh;
use crate::skeleton::{Joint, Skeleton};

/// A tiny deterministic generator in [0, 1).
pub fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    }
}

/// A w × h grid of unit squares in the xy-plane, two triangles each (the square at (x, y)
/// is triangles 2(y w + x) and 2(y w + x) + 1), vertex (x, y) at index y (w + 1) + x.
pub fn grid(w: usize, h: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let positions = (0..(w + 1) * (h + 1)).map(|i| DVec3::new((i % (w + 1)) as f64, (i / (w + 1)) as f64, 0.0)).collect();
    let vertex = |x: usize, y: usize| (y * (w + 1) + x) as u32;
    let mut triangles = Vec::new();
    for y in 0..h {
        for x in 0..w {
            triangles.push([vertex(x, y), vertex(x + 1, y), vertex(x + 1, y + 1)]);
            triangles.push([vertex(x, y), vertex(x + 1, y + 1), vertex(x, y + 1)]);
        }
    }
    (positions, triangles)
}

/// Outward-wound UV sphere.
pub fn uv_sphere(radius: f64, segments: usize, rings: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let mut p = vec![DVec3::new(0.0, -radius, 0.0)];
    for i in 1..rings {
        let phi = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let th = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            p.push(radius * DVec3::new(phi.sin() * th.cos(), -phi.cos(), phi.sin() * th.sin()));
        }
    }
    p.push(DVec3::new(0.0, radius, 0.0));
    let (t, _) = tube_triangles(rings - 1, segments, true);
    (p, t)
}

/// Triangles of `rings` rings of `segments` vertices (ring-major after an optional bottom
/// pole), closed around; with `caps` a bottom pole (index 0) and top pole (last) are added.
/// Returns triangles oriented so that normals point away from the axis when the ring angle
/// increases from +X towards −Z... the caller checks orientation with the signed volume.
fn tube_triangles(rings: usize, segments: usize, caps: bool) -> (Vec<[u32; 3]>, usize) {
    let base = if caps { 1 } else { 0 };
    let idx = |i: usize, j: usize| (base + i * segments + (j % segments)) as u32;
    let mut t = Vec::new();
    for i in 0..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (idx(i, j), idx(i, j + 1), idx(i + 1, j + 1), idx(i + 1, j));
            t.push([a, c, b]);
            t.push([a, d, c]);
        }
    }
    if caps {
        let top = (base + rings * segments) as u32;
        for j in 0..segments {
            t.push([0, idx(0, j), idx(0, j + 1)]);
            t.push([top, idx(rings - 1, j + 1), idx(rings - 1, j)]);
        }
    }
    (t, base)
}

/// Parameters of the synthetic body. 1.0 everywhere is the "source woman".
#[derive(Clone, Copy, Debug)]
pub struct BodyParams {
    /// Height in metres.
    pub height: f64,
    pub hip_scale: f64,
    pub waist_scale: f64,
    /// Extra front depth at the lower belly, metres.
    pub belly: f64,
    /// Height fraction of the belly's centre.
    pub belly_height: f64,
    pub chest_scale: f64,
    pub leg_scale: f64,
}

impl Default for BodyParams {
    fn default() -> Self {
        Self { height: 1.6, hip_scale: 1.0, waist_scale: 1.0, belly: 0.0, belly_height: 0.57, chest_scale: 1.0, leg_scale: 1.0 }
    }
}

pub const BODY_RINGS: usize = 72;
pub const BODY_SEGMENTS: usize = 48;

/// Heights (fractions of the height) of the landmarks.
pub const KNEE: f64 = 0.28;
pub const HIP: f64 = 0.52;
pub const WAIST: f64 = 0.62;

fn smooth(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl BodyParams {
    /// (rx, rz_front, rz_back) at height fraction h.
    pub fn radii(&self, h: f64) -> (f64, f64, f64) {
        let (l, hp, w, c) = (self.leg_scale, self.hip_scale, self.waist_scale, self.chest_scale);
        let keys: [(f64, f64, f64, f64); 11] = [
            (0.0, 0.05 * l, 0.05 * l, 0.05 * l),
            (0.04, 0.06 * l, 0.06 * l, 0.06 * l),
            (0.28, 0.10 * l, 0.08 * l, 0.08 * l),
            (0.45, 0.165 * hp, 0.105 * hp, 0.115 * hp),
            (0.52, 0.18 * hp, 0.11 * hp, 0.13 * hp),
            (0.62, 0.13 * w, 0.09 * w, 0.09 * w),
            (0.72, 0.16 * c, 0.12 * c, 0.10 * c),
            (0.82, 0.19 * c, 0.08, 0.08),
            (0.87, 0.06, 0.06, 0.06),
            (0.93, 0.09, 0.10, 0.10),
            (1.0, 0.04, 0.04, 0.04),
        ];
        let mut k = 0;
        while k + 2 < keys.len() && h > keys[k + 1].0 {
            k += 1;
        }
        let (a, b) = (keys[k], keys[k + 1]);
        let s = smooth((h - a.0) / (b.0 - a.0));
        let lerp = |x: f64, y: f64| x + (y - x) * s;
        let mut front = lerp(a.2, b.2);
        // Belly: a bump on the front between hips and waist.
        let bump = (-((h - self.belly_height) / 0.045).powi(2)).exp();
        front += self.belly * bump;
        (lerp(a.1, b.1), front, lerp(a.3, b.3))
    }

    /// Surface point at height fraction h, ring angle θ (θ = 0 at +X, π/2 at +Z = front).
    pub fn surface(&self, h: f64, theta: f64) -> DVec3 {
        let (rx, rf, rb) = self.radii(h);
        let rz = if theta.sin() >= 0.0 { rf } else { rb };
        DVec3::new(rx * theta.cos(), h * self.height, rz * theta.sin())
    }

    /// Outward offset of the surface point by `offset` metres, horizontally (along the
    /// ellipse normal).
    pub fn offset_surface(&self, h: f64, theta: f64, offset: f64) -> DVec3 {
        let (rx, rf, rb) = self.radii(h);
        let rz = if theta.sin() >= 0.0 { rf } else { rb };
        let n = DVec3::new(theta.cos() / rx, 0.0, theta.sin() / rz).normalize();
        self.surface(h, theta) + offset * n
    }

    pub fn body(&self) -> TriMesh {
        self.body_with(BODY_RINGS, BODY_SEGMENTS)
    }

    /// The body at another resolution (a different topology).
    pub fn body_with(&self, rings: usize, segments: usize) -> TriMesh {
        let mut p = vec![Vec3::new(0.0, 0.0, 0.0)];
        for i in 0..rings {
            let h = (i as f64 + 0.5) / rings as f64;
            for j in 0..segments {
                let th = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
                p.push(self.surface(h, th).as_vec3());
            }
        }
        p.push(Vec3::new(0.0, self.height as f32, 0.0));
        let (t, _) = tube_triangles(rings, segments, true);
        orient_outward(TriMesh::new(p, t))
    }

    pub fn skeleton(&self) -> Skeleton {
        let h = self.height as f32;
        let sh = (0.12 * self.chest_scale) as f32;
        let j = |name: &str, parent: Option<usize>, p: Vec3| Joint { name: name.into(), parent, position: p };
        Skeleton {
            joints: vec![
                j("Root", None, Vec3::ZERO),
                j("Hips", Some(0), Vec3::new(0.0, HIP as f32 * h, 0.0)),
                j("Spine", Some(1), Vec3::new(0.0, WAIST as f32 * h, 0.0)),
                j("Chest", Some(2), Vec3::new(0.0, 0.74 * h, 0.0)),
                j("Neck", Some(3), Vec3::new(0.0, 0.84 * h, 0.0)),
                j("Head", Some(4), Vec3::new(0.0, 0.95 * h, 0.0)),
                j("Knee", Some(1), Vec3::new(0.0, KNEE as f32 * h, 0.0)),
                j("Ankle", Some(6), Vec3::new(0.0, 0.04 * h, 0.0)),
                j("LeftShoulder", Some(3), Vec3::new(sh, 0.80 * h, 0.0)),
                j("RightShoulder", Some(3), Vec3::new(-sh, 0.80 * h, 0.0)),
            ],
            declared_humanoid: None,
        }
    }

    pub fn character(&self) -> Character {
        Character::new(self.body(), self.skeleton())
    }
}

fn orient_outward(mut m: TriMesh) -> TriMesh {
    if m.signed_volume() < 0.0 {
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
    }
    m
}

/// An open tube garment from a ring function: `ring(s, θ)` for s ∈ [0, 1] top to bottom.
/// Split at θ = 0 (a side seam with UVs in metres: arc length, height).
pub fn tube_garment(name: &str, rings: usize, segments: usize, ring: impl Fn(f64, f64) -> DVec3) -> Garment {
    let mut p = Vec::new();
    let mut uv = Vec::new();
    for i in 0..rings {
        let s = i as f64 / (rings - 1) as f64;
        let mut arc = 0.0;
        let mut prev = ring(s, 0.0);
        for j in 0..=segments {
            let th = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            let q = ring(s, th);
            arc += q.distance(prev);
            prev = q;
            p.push(q.as_vec3());
            uv.push(Vec2::new(arc as f32, q.y as f32));
        }
    }
    let w = segments + 1;
    let mut t = Vec::new();
    for i in 0..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = ((i * w + j) as u32, (i * w + j + 1) as u32, ((i + 1) * w + j + 1) as u32, ((i + 1) * w + j) as u32);
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    Garment::new(name, TriMesh::new(p, t)).with_uv(uv)
}

/// A-line skirt: `tight_offset` (m) off the body from the waist down to the hips, then a
/// straight flare to `flare` × the hip radii at hem height `hem` (fraction of the height).
pub fn a_line_skirt(body: &BodyParams, rings: usize, segments: usize, tight_offset: f64, flare: f64, hem: f64) -> Garment {
    let top = WAIST - 0.005;
    let tight_rings = ((rings as f64) * (top - HIP) / (top - hem)).round().max(2.0);
    let s_hip = tight_rings / (rings as f64 - 1.0);
    tube_garment("skirt", rings, segments, move |s, th| {
        if s <= s_hip {
            let h = top - (top - HIP) * s / s_hip;
            body.offset_surface(h, th, tight_offset)
        } else {
            let u = (s - s_hip) / (1.0 - s_hip);
            let a = body.offset_surface(HIP, th, tight_offset);
            let (rx, rf, rb) = body.radii(HIP);
            let rz = if th.sin() >= 0.0 { rf } else { rb };
            let b = DVec3::new(flare * rx * th.cos(), 0.0, flare * rz * th.sin());
            let y = (HIP + (hem - HIP) * u) * body.height;
            let xz = a * (1.0 - u) + b * u;
            DVec3::new(xz.x, y, xz.z)
        }
    })
}

/// A tight band `offset` off the body between two height fractions (top > bottom).
pub fn tight_band(body: &BodyParams, rings: usize, segments: usize, offset: f64, top: f64, bottom: f64) -> Garment {
    let mut g = tube_garment("band", rings, segments, move |s, th| body.offset_surface(top + (bottom - top) * s, th, offset));
    g.name = "band".into();
    g
}
