//! Reading MakeHuman morph targets (`*.target.gz`): gzipped text with one `index dx dy dz`
//! line per moved vertex and `#` comments, in the base mesh's frame and units
//! (decimetres; DATA.md, "Files").

use std::io::Read;
use std::path::Path;

use flate2::read::GzDecoder;
use glam::DVec3;

use crate::AssetError;

/// The vertex offsets of one target, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Target {
    pub offsets: Vec<(u32, DVec3)>,
}

/// Parses a target's text; `source_name` is used in error messages.
pub fn parse_target(text: &str, source_name: &str) -> Result<Target, AssetError> {
    let mut offsets = Vec::new();
    for (line_index, line) in text.lines().enumerate() {
        let error = |message: String| AssetError::Parse { source_name: source_name.to_owned(), line: line_index + 1, message };
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let [index, dx, dy, dz] = words[..] else {
            return Err(error(format!("expected 'index dx dy dz', found {} fields", words.len())));
        };
        let index: u32 = index.parse().map_err(|_| error(format!("'{index}' is not a vertex index")))?;
        let mut offset = [0.0f64; 3];
        for (value, word) in offset.iter_mut().zip([dx, dy, dz]) {
            *value = word.parse().map_err(|_| error(format!("'{word}' is not a number")))?;
        }
        offsets.push((index, DVec3::from_array(offset)));
    }
    Ok(Target { offsets })
}

/// Reads and parses a gzipped target file.
pub fn read_target_gz(path: &Path) -> Result<Target, AssetError> {
    let file = std::fs::File::open(path).map_err(AssetError::io(path))?;
    let mut text = String::new();
    GzDecoder::new(file).read_to_string(&mut text).map_err(AssetError::io(path))?;
    parse_target(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::write::GzEncoder;
    use flate2::Compression;
    use std::io::Write;

    #[test]
    fn parses_offsets_and_skips_comments() {
        let target = parse_target("# a target\n0 -.03 2.78 .133\n\n17 1 -2 3e-1 # trailing\n", "t").unwrap();
        assert_eq!(target.offsets, vec![(0, DVec3::new(-0.03, 2.78, 0.133)), (17, DVec3::new(1.0, -2.0, 0.3))]);
    }

    #[test]
    fn rejects_short_lines_and_bad_numbers() {
        assert!(matches!(parse_target("1 2 3\n", "t"), Err(AssetError::Parse { line: 1, .. })));
        assert!(parse_target("-1 0 0 0\n", "t").is_err());
        assert!(parse_target("1 0 x 0\n", "t").is_err());
    }

    #[test]
    fn reads_gzipped_files() {
        let dir = std::env::temp_dir().join(format!("regrade-assets-target-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("test.target.gz");
        let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
        encoder.write_all(b"# test\n3 0.5 0 -0.25\n").unwrap();
        std::fs::write(&path, encoder.finish().unwrap()).unwrap();
        let target = read_target_gz(&path).unwrap();
        assert_eq!(target.offsets, vec![(3, DVec3::new(0.5, 0.0, -0.25))]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
