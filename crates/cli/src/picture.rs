//! Pictures without a browser: a front view of a dressed body, rasterised with a depth
//! buffer and flat Lambert shading, a 5×7 bitmap font for labels, and a PNG writer (zlib
//! through `flate2`). Used for the batch's contact sheet.

use std::io::Write as _;

use glam::Vec3;

/// An RGB image, rows top to bottom.
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[u8; 3]>,
}

impl Image {
    pub fn new(width: usize, height: usize, background: [u8; 3]) -> Self {
        Self { width, height, pixels: vec![background; width * height] }
    }

    fn set(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = colour;
        }
    }

    /// Copies `other` with its top-left corner at (x, y), clipped.
    pub fn blit(&mut self, other: &Image, x: usize, y: usize) {
        for row in 0..other.height {
            for col in 0..other.width {
                self.set((x + col) as i64, (y + row) as i64, other.pixels[row * other.width + col]);
            }
        }
    }

    /// A rectangle's outline.
    pub fn frame(&mut self, x: usize, y: usize, width: usize, height: usize, colour: [u8; 3]) {
        for i in 0..width {
            self.set((x + i) as i64, y as i64, colour);
            self.set((x + i) as i64, (y + height - 1) as i64, colour);
        }
        for j in 0..height {
            self.set(x as i64, (y + j) as i64, colour);
            self.set((x + width - 1) as i64, (y + j) as i64, colour);
        }
    }

    /// Text in the 5×7 font (upper case; characters it lacks draw as blanks), `scale` pixels
    /// per font pixel, top-left at (x, y).
    pub fn text(&mut self, x: usize, y: usize, text: &str, scale: usize, colour: [u8; 3]) {
        for (i, c) in text.chars().enumerate() {
            let columns = glyph(c.to_ascii_uppercase());
            let left = x + i * 6 * scale;
            for (col, bits) in columns.iter().enumerate() {
                for row in 0..7 {
                    if bits >> row & 1 == 1 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                self.set((left + col * scale + dx) as i64, (y + row * scale + dy) as i64, colour);
                            }
                        }
                    }
                }
            }
        }
    }

    /// The image as a PNG file (8-bit RGB, no interlace).
    pub fn png(&self) -> Vec<u8> {
        fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
            out.extend_from_slice(&(data.len() as u32).to_be_bytes());
            let start = out.len();
            out.extend_from_slice(kind);
            out.extend_from_slice(data);
            let crc = crc32fast::hash(&out[start..]);
            out.extend_from_slice(&crc.to_be_bytes());
        }
        let mut raw = Vec::with_capacity(self.height * (1 + 3 * self.width));
        for row in self.pixels.chunks(self.width) {
            raw.push(0);
            raw.extend(row.iter().flatten());
        }
        let mut encoder = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        encoder.write_all(&raw).expect("writing to memory");
        let compressed = encoder.finish().expect("writing to memory");
        let mut header = Vec::new();
        header.extend_from_slice(&(self.width as u32).to_be_bytes());
        header.extend_from_slice(&(self.height as u32).to_be_bytes());
        header.extend_from_slice(&[8, 2, 0, 0, 0]);
        let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
        chunk(&mut out, b"IHDR", &header);
        chunk(&mut out, b"IDAT", &compressed);
        chunk(&mut out, b"IEND", &[]);
        out
    }
}

/// A mesh to draw: positions (metres), triangles and a colour.
pub struct Shape<'a> {
    pub positions: &'a [Vec3],
    pub triangles: &'a [[u32; 3]],
    pub colour: [f32; 3],
}

/// A front view (looking down −Z, +Y up) of the shapes, framed on the first shape's bounds
/// (the body), with a depth buffer. Triangles are shaded by |n·l| so either winding lights.
pub fn front_view(shapes: &[Shape<'_>], width: usize, height: usize, background: [u8; 3]) -> Image {
    let mut image = Image::new(width, height, background);
    let Some(frame) = shapes.first().filter(|s| !s.positions.is_empty()) else { return image };
    let (lo, hi) = frame.positions.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    let size = hi - lo;
    let scale = 0.92 * (width as f32 / size.x.max(1e-6)).min(height as f32 / size.y.max(1e-6));
    let centre = (lo + hi) / 2.0;
    let to_screen = |p: Vec3| Vec3::new(width as f32 / 2.0 + (p.x - centre.x) * scale, height as f32 / 2.0 - (p.y - centre.y) * scale, p.z);
    let light = Vec3::new(-0.3, 0.45, 1.0).normalize();
    let mut depth = vec![f32::NEG_INFINITY; width * height];
    for shape in shapes {
        for t in shape.triangles {
            let [a, b, c] = t.map(|v| shape.positions.get(v as usize).copied().unwrap_or(Vec3::NAN));
            let normal = (b - a).cross(c - a).normalize_or_zero();
            if normal == Vec3::ZERO {
                continue;
            }
            let shade = 0.3 + 0.7 * normal.dot(light).abs();
            let colour = shape.colour.map(|c| (c * shade * 255.0).clamp(0.0, 255.0) as u8);
            let [a, b, c] = [a, b, c].map(to_screen);
            let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
            if area.abs() < 1e-9 {
                continue;
            }
            let x0 = a.x.min(b.x).min(c.x).floor().max(0.0) as usize;
            let x1 = (a.x.max(b.x).max(c.x).ceil() as usize).min(width.saturating_sub(1));
            let y0 = a.y.min(b.y).min(c.y).floor().max(0.0) as usize;
            let y1 = (a.y.max(b.y).max(c.y).ceil() as usize).min(height.saturating_sub(1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                    let wa = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
                    let wb = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
                    let wc = 1.0 - wa - wb;
                    if wa < 0.0 || wb < 0.0 || wc < 0.0 {
                        continue;
                    }
                    let z = wa * a.z + wb * b.z + wc * c.z;
                    let k = y * width + x;
                    if z > depth[k] {
                        depth[k] = z;
                        image.pixels[k] = colour;
                    }
                }
            }
        }
    }
    image
}

/// A 5×7 glyph as five columns, bit 0 the top row.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [0x3E, 0x51, 0x49, 0x45, 0x3E],
        '1' => [0x00, 0x42, 0x7F, 0x40, 0x00],
        '2' => [0x42, 0x61, 0x51, 0x49, 0x46],
        '3' => [0x21, 0x41, 0x45, 0x4B, 0x31],
        '4' => [0x18, 0x14, 0x12, 0x7F, 0x10],
        '5' => [0x27, 0x45, 0x45, 0x45, 0x39],
        '6' => [0x3C, 0x4A, 0x49, 0x49, 0x30],
        '7' => [0x01, 0x71, 0x09, 0x05, 0x03],
        '8' => [0x36, 0x49, 0x49, 0x49, 0x36],
        '9' => [0x06, 0x49, 0x49, 0x29, 0x1E],
        'A' => [0x7E, 0x11, 0x11, 0x11, 0x7E],
        'B' => [0x7F, 0x49, 0x49, 0x49, 0x36],
        'C' => [0x3E, 0x41, 0x41, 0x41, 0x22],
        'D' => [0x7F, 0x41, 0x41, 0x22, 0x1C],
        'E' => [0x7F, 0x49, 0x49, 0x49, 0x41],
        'F' => [0x7F, 0x09, 0x09, 0x09, 0x01],
        'G' => [0x3E, 0x41, 0x49, 0x49, 0x7A],
        'H' => [0x7F, 0x08, 0x08, 0x08, 0x7F],
        'I' => [0x00, 0x41, 0x7F, 0x41, 0x00],
        'J' => [0x20, 0x40, 0x41, 0x3F, 0x01],
        'K' => [0x7F, 0x08, 0x14, 0x22, 0x41],
        'L' => [0x7F, 0x40, 0x40, 0x40, 0x40],
        'M' => [0x7F, 0x02, 0x0C, 0x02, 0x7F],
        'N' => [0x7F, 0x04, 0x08, 0x10, 0x7F],
        'O' => [0x3E, 0x41, 0x41, 0x41, 0x3E],
        'P' => [0x7F, 0x09, 0x09, 0x09, 0x06],
        'Q' => [0x3E, 0x41, 0x51, 0x21, 0x5E],
        'R' => [0x7F, 0x09, 0x19, 0x29, 0x46],
        'S' => [0x46, 0x49, 0x49, 0x49, 0x31],
        'T' => [0x01, 0x01, 0x7F, 0x01, 0x01],
        'U' => [0x3F, 0x40, 0x40, 0x40, 0x3F],
        'V' => [0x1F, 0x20, 0x40, 0x20, 0x1F],
        'W' => [0x3F, 0x40, 0x38, 0x40, 0x3F],
        'X' => [0x63, 0x14, 0x08, 0x14, 0x63],
        'Y' => [0x07, 0x08, 0x70, 0x08, 0x07],
        'Z' => [0x61, 0x51, 0x49, 0x45, 0x43],
        '-' => [0x08, 0x08, 0x08, 0x08, 0x08],
        '_' => [0x40, 0x40, 0x40, 0x40, 0x40],
        '.' => [0x00, 0x60, 0x60, 0x00, 0x00],
        ',' => [0x00, 0x50, 0x30, 0x00, 0x00],
        ':' => [0x00, 0x36, 0x36, 0x00, 0x00],
        '/' => [0x20, 0x10, 0x08, 0x04, 0x02],
        '>' => [0x00, 0x41, 0x22, 0x14, 0x08],
        '<' => [0x08, 0x14, 0x22, 0x41, 0x00],
        '=' => [0x14, 0x14, 0x14, 0x14, 0x14],
        '+' => [0x08, 0x08, 0x3E, 0x08, 0x08],
        '%' => [0x23, 0x13, 0x08, 0x64, 0x62],
        '(' => [0x00, 0x1C, 0x22, 0x41, 0x00],
        ')' => [0x00, 0x41, 0x22, 0x1C, 0x00],
        '°' => [0x00, 0x06, 0x09, 0x09, 0x06],
        _ => [0; 5],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_in_front_hides_one_behind_it() {
        let back = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
        let front = [Vec3::new(-0.2, -0.2, 0.5), Vec3::new(0.2, -0.2, 0.5), Vec3::new(0.0, 0.2, 0.5)];
        let shapes = [
            Shape { positions: &back, triangles: &[[0, 1, 2]], colour: [1.0, 0.0, 0.0] },
            Shape { positions: &front, triangles: &[[0, 1, 2]], colour: [0.0, 0.0, 1.0] },
        ];
        let image = front_view(&shapes, 40, 40, [255, 255, 255]);
        let at = |x: usize, y: usize| image.pixels[y * 40 + x];
        assert!(at(20, 20)[2] > 0 && at(20, 20)[0] == 0, "the nearer triangle is drawn over the farther");
        assert!(at(20, 35)[0] > 0 && at(20, 35)[2] == 0, "the farther one shows where nothing covers it");
        assert_eq!(at(1, 1), [255, 255, 255]);
    }

    #[test]
    fn the_png_has_its_signature_size_and_valid_chunk_crcs() {
        let mut image = Image::new(7, 3, [10, 20, 30]);
        image.text(0, 0, "A", 1, [255, 0, 0]);
        let png = image.png();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 7);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 3);
        let mut at = 8;
        let mut kinds = Vec::new();
        while at < png.len() {
            let length = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
            let crc = u32::from_be_bytes(png[at + 8 + length..at + 12 + length].try_into().unwrap());
            assert_eq!(crc32fast::hash(&png[at + 4..at + 8 + length]), crc);
            kinds.push(String::from_utf8_lossy(&png[at + 4..at + 8]).into_owned());
            at += 12 + length;
        }
        assert_eq!(kinds, ["IHDR", "IDAT", "IEND"]);
        let mut raw = Vec::new();
        let idat_len = u32::from_be_bytes(png[33..37].try_into().unwrap()) as usize;
        std::io::Read::read_to_end(&mut flate2::read::ZlibDecoder::new(&png[41..41 + idat_len]), &mut raw).unwrap();
        assert_eq!(raw.len(), 3 * (1 + 7 * 3));
        assert_eq!(&raw[1..4], &[10, 20, 30], "the letter A leaves the top-left pixel empty");
        assert_eq!(&raw[4..7], &[255, 0, 0], "and fills the top of its second column");
    }
}
