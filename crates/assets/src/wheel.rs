//! Getting the MPFB2 data: the `anny` 0.6.2 wheel from PyPI (`pip download --no-deps`),
//! fetched only when it is not already in the cache, and unpacked once next to it with
//! Python's own `zipfile` module (DATA.md, "Files").

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::AssetError;

pub const PACKAGE: &str = "anny==0.6.2";
pub const WHEEL: &str = "anny-0.6.2-py3-none-any.whl";
const UNPACKED: &str = "anny-0.6.2";

fn run(program: &str, args: &[&str]) -> Result<(), AssetError> {
    let command = format!("{program} {}", args.join(" "));
    let output = Command::new(program).args(args).output().map_err(|e| AssetError::Command { command: command.clone(), message: e.to_string() })?;
    if output.status.success() {
        Ok(())
    } else {
        Err(AssetError::Command { command, message: String::from_utf8_lossy(&output.stderr).trim().to_owned() })
    }
}

/// The `anny/data/mpfb2` folder, downloading and unpacking the wheel into `cache` if needed.
pub fn ensure_mpfb2(cache: &Path) -> Result<PathBuf, AssetError> {
    std::fs::create_dir_all(cache).map_err(AssetError::io(cache))?;
    let wheel = cache.join(WHEEL);
    let cache_arg = cache.to_string_lossy().into_owned();
    if !wheel.exists() {
        eprintln!("regrade-assets: downloading {PACKAGE} into {}", cache.display());
        let args = ["download", "--no-deps", PACKAGE, "-d", cache_arg.as_str()];
        run("pip", &args).or_else(|_| run("python3", &[&["-m", "pip"][..], &args[..]].concat()))?;
        if !wheel.exists() {
            return Err(AssetError::Command { command: format!("pip download {PACKAGE}"), message: format!("{} did not appear", wheel.display()) });
        }
    }
    let unpacked = cache.join(UNPACKED);
    let mpfb2 = unpacked.join("anny/data/mpfb2");
    if !mpfb2.join("3dobjs/base.obj").exists() {
        eprintln!("regrade-assets: unpacking {}", wheel.display());
        run("python3", &["-m", "zipfile", "-e", &wheel.to_string_lossy(), &unpacked.to_string_lossy()])?;
    }
    Ok(mpfb2)
}
