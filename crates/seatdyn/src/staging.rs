//! The staging folders of the result sets being written in this process, and how a
//! path inside one is named in results: by the path it will have once its set is
//! published ([`crate::result_set`] registers the folders; provenance and messages
//! name files through [`shown`]).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The sets being written in this process: (staging folder, destination).
static ACTIVE: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

/// How a result names the file `path`: a file inside a set being written (a study's
/// generated identification file, a nested job's output) by the path it will have
/// once that set is published; any other path as given.
pub fn shown(path: &Path) -> String {
    let mut p = match std::path::absolute(path) {
        Ok(p) => p,
        Err(_) => return path.display().to_string(),
    };
    let active = ACTIVE.lock().unwrap_or_else(|e| e.into_inner());
    let mut mapped = false;
    // Innermost first: a nested set's staging folder lies inside its parent's.
    while let Some((from, to)) = active.iter().rev().find(|(from, _)| p.starts_with(from)) {
        p = to.join(p.strip_prefix(from).unwrap_or(Path::new("")));
        mapped = true;
    }
    if mapped {
        p.display().to_string()
    } else {
        path.display().to_string()
    }
}

/// Registers the set being written into `staging` and published at `dest`.
pub fn begin(staging: &Path, dest: &Path) {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).push((staging.to_path_buf(), dest.to_path_buf()));
}

/// Forgets the set written into `staging` (published or dropped).
pub fn end(staging: &Path) {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner()).retain(|(s, _)| s != staging);
}
