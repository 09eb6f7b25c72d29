//! The studies, models and study data built into the library (`build.rs` embeds the
//! repository's `studies/`, `models/` and `data/boucwen/`). A study named without a
//! file is read from the current folder's `studies/` when there is one, else from
//! this bundle, written once to a cache folder (`SEATDYN_BUNDLE_DIR`, else
//! `$XDG_CACHE_HOME/seatdyn`, `~/.cache/seatdyn` or the temporary folder) under a name
//! that carries the bundle's digest, so an installed binary needs no checkout.

use seatdyn::failure::{failed, Failure};
use std::path::{Path, PathBuf};

include!(concat!(env!("OUT_DIR"), "/bundle.rs"));

/// The names of the bundled studies (`studies/NAME.toml`, without the fitting files
/// that a study reads).
pub fn studies() -> Vec<&'static str> {
    FILES
        .iter()
        .filter_map(|(p, _)| p.strip_prefix("studies/")?.strip_suffix(".toml"))
        .filter(|n| !n.contains("-fit"))
        .collect()
}

/// The bundle's folder on disk, written there first if it is not yet.
pub fn root() -> Result<PathBuf, Failure> {
    let base = std::env::var_os("SEATDYN_BUNDLE_DIR")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("XDG_CACHE_HOME").map(|d| PathBuf::from(d).join("seatdyn")))
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache/seatdyn")))
        .unwrap_or_else(|| std::env::temp_dir().join("seatdyn"));
    write_to(&base)
}

/// The marker written into a bundle folder once every file is in place.
const COMPLETE: &str = ".complete";

/// Writes the bundle under `base` (`bundle-VERSION-DIGEST`) and returns its folder.
/// A folder marked complete is used as it is; otherwise the files that differ or are
/// missing are written, each atomically, and then the marker.
fn write_to(base: &Path) -> Result<PathBuf, Failure> {
    let root = base.join(format!("bundle-{}-{DIGEST}", env!("CARGO_PKG_VERSION")));
    if root.join(COMPLETE).is_file() {
        return Ok(root);
    }
    let write = |file: &Path, bytes: &[u8]| -> std::io::Result<()> {
        std::fs::create_dir_all(file.parent().unwrap_or(&root))?;
        seatdyn::output::write_atomic(file, bytes)
    };
    for (p, bytes) in FILES {
        let file = root.join(p);
        if std::fs::read(&file).is_ok_and(|b| b == *bytes) {
            continue;
        }
        write(&file, bytes).map_err(|e| failed(format!("cannot write the bundled {p} to {}: {e}", file.display())))?;
    }
    write(&root.join(COMPLETE), b"")
        .map_err(|e| failed(format!("cannot write the bundle's marker in {}: {e}", root.display())))?;
    Ok(root)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the repository's own files. Every study of the README is bundled
    /// byte for byte, with the models and data it reads, and the bundle written to
    /// disk holds the same bytes.
    #[test]
    fn the_bundle_holds_the_repository_files() {
        let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let names = studies();
        for s in
            ["suspension-seat", "cushion-dynamic-stiffness", "bus-seat", "pilot-cushion-chaos", "boucwen-benchmark"]
        {
            assert!(names.contains(&s), "{s} not in {names:?}");
        }
        for (p, bytes) in FILES {
            assert_eq!(std::fs::read(repo.join(p)).unwrap(), *bytes, "{p}");
        }
        assert!(FILES.iter().any(|(p, _)| *p == "data/boucwen/uval_multisine.mat"));
        let dir = std::env::temp_dir().join(format!("seatdyn-bundle-{}", std::process::id()));
        let root = write_to(&dir).unwrap();
        for (p, bytes) in FILES {
            assert_eq!(std::fs::read(root.join(p)).unwrap(), *bytes, "{p}");
        }
        assert!(root.join(COMPLETE).is_file());
        // A bundle folder left incomplete (a file missing, no marker) is completed.
        std::fs::remove_file(root.join(COMPLETE)).unwrap();
        std::fs::remove_file(root.join(FILES[0].0)).unwrap();
        assert_eq!(write_to(&dir).unwrap(), root);
        assert_eq!(std::fs::read(root.join(FILES[0].0)).unwrap(), FILES[0].1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
