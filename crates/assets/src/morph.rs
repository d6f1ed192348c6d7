//! Morphing the base mesh: base positions plus the weighted sum of target offsets, with the
//! macro targets weighted by [`Macros::target_weight`] and named extra targets by hand
//! (DATA.md, "Macro weighting"). Targets are read once and kept.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::macro_weights::Macros;
use crate::target_read::{read_target_gz, Target};
use crate::AssetError;

/// The folders, relative to `targets/`, whose files are macro targets.
const MACRO_TARGET_FOLDERS: [&str; 4] = ["macrodetails", "macrodetails/height", "macrodetails/proportions", "breast"];

/// The targets of an MPFB2 data folder.
pub struct TargetLibrary {
    targets_root: PathBuf,
    /// `(path relative to targets/ without .target.gz, file stem)`, sorted.
    macro_targets: Vec<(String, String)>,
    loaded: BTreeMap<String, Target>,
}

/// One target applied to a character, for the record.
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedTarget {
    /// Relative to `targets/`, without `.target.gz`.
    pub name: String,
    pub weight: f64,
}

impl TargetLibrary {
    /// Lists the macro targets under `<mpfb2>/targets`.
    pub fn open(mpfb2: &Path) -> Result<TargetLibrary, AssetError> {
        let targets_root = mpfb2.join("targets");
        let mut macro_targets = Vec::new();
        for folder in MACRO_TARGET_FOLDERS {
            let dir = targets_root.join(folder);
            for entry in std::fs::read_dir(&dir).map_err(AssetError::io(&dir))? {
                let entry = entry.map_err(AssetError::io(&dir))?;
                let file_name = entry.file_name().to_string_lossy().into_owned();
                if let Some(stem) = file_name.strip_suffix(".target.gz") {
                    // Only files whose every name word is a macro factor (not breast-dist-decr).
                    if Macros::default().target_weight(stem).is_some() {
                        macro_targets.push((format!("{folder}/{stem}"), stem.to_owned()));
                    }
                }
            }
        }
        macro_targets.sort();
        if macro_targets.is_empty() {
            return Err(AssetError::DataMismatch(format!("no macro targets under {}", targets_root.display())));
        }
        Ok(TargetLibrary { targets_root, macro_targets, loaded: BTreeMap::new() })
    }

    pub fn macro_target_count(&self) -> usize {
        self.macro_targets.len()
    }

    /// The targets and weights a character gets: the macro targets of non-zero weight, then
    /// the extra targets, each list sorted by name.
    pub fn recipe(&self, macros: &Macros, extra: &[(&str, f64)]) -> Vec<AppliedTarget> {
        let mut applied: Vec<AppliedTarget> = self
            .macro_targets
            .iter()
            .filter_map(|(name, stem)| macros.target_weight(stem).filter(|&w| w != 0.0).map(|weight| AppliedTarget { name: name.clone(), weight }))
            .collect();
        let mut extras: Vec<AppliedTarget> = extra.iter().map(|&(name, weight)| AppliedTarget { name: name.to_owned(), weight }).collect();
        extras.sort_by(|a, b| a.name.cmp(&b.name));
        applied.extend(extras);
        applied
    }

    /// `base + Σ weight · offsets` over the recipe, summed in recipe order.
    pub fn morph(&mut self, base: &[DVec3], recipe: &[AppliedTarget]) -> Result<Vec<DVec3>, AssetError> {
        let mut positions = base.to_vec();
        for applied in recipe {
            let target = self.load(&applied.name)?;
            for &(index, offset) in &target.offsets {
                let vertex = positions.get_mut(index as usize).ok_or_else(|| {
                    AssetError::DataMismatch(format!("target {} moves vertex {index} of {}", applied.name, base.len()))
                })?;
                *vertex += applied.weight * offset;
            }
        }
        Ok(positions)
    }

    fn load(&mut self, name: &str) -> Result<&Target, AssetError> {
        if !self.loaded.contains_key(name) {
            let target = read_target_gz(&self.targets_root.join(format!("{name}.target.gz")))?;
            self.loaded.insert(name.to_owned(), target);
        }
        self.loaded.get(name).ok_or_else(|| AssetError::DataMismatch(format!("target {name} vanished")))
    }
}
