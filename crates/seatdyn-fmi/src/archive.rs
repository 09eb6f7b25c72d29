//! An FMU unpacked into a private temporary folder, removed when dropped. Entries that
//! would land outside the folder, and archives beyond a size budget, are refused.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The most an FMU may unpack to, bytes (a zip bomb stops here).
pub const MAX_UNPACKED: u64 = 4 << 30;
/// The most entries an FMU may hold.
pub const MAX_ENTRIES: usize = 100_000;

/// An unpacked FMU.
#[derive(Debug)]
pub struct Unpacked {
    dir: PathBuf,
}

impl Unpacked {
    /// The folder holding `modelDescription.xml`, `binaries/`, `resources/`.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Unpacks `fmu` (a zip archive) into a new temporary folder.
    pub fn extract(fmu: &Path) -> Result<Unpacked, String> {
        static SERIAL: AtomicU64 = AtomicU64::new(0);
        let file = std::fs::File::open(fmu).map_err(|e| format!("cannot open it: {e}"))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("not an FMU (a zip archive): {e}"))?;
        if zip.len() > MAX_ENTRIES {
            return Err(format!("{} entries: more than the {MAX_ENTRIES} an FMU may hold", zip.len()));
        }
        let dir = std::env::temp_dir().join(format!(
            "seatdyn-fmu-{}-{}",
            std::process::id(),
            SERIAL.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let unpacked = Unpacked { dir };
        let mut budget = MAX_UNPACKED;
        for i in 0..zip.len() {
            let mut entry = zip.by_index(i).map_err(|e| format!("entry {i}: {e}"))?;
            let name = entry.name().map(|n| n.into_owned()).unwrap_or_else(|_| format!("entry {i}"));
            let rel =
                entry.enclosed_name().ok_or_else(|| format!("entry `{name}` would unpack outside the FMU's folder"))?;
            let target = unpacked.dir.join(rel);
            if entry.is_dir() {
                std::fs::create_dir_all(&target).map_err(|e| format!("entry `{name}`: {e}"))?;
                continue;
            }
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(|e| format!("entry `{name}`: {e}"))?;
            }
            let mut out = std::fs::File::create(&target).map_err(|e| format!("entry `{name}`: {e}"))?;
            let copied = std::io::copy(&mut (&mut entry).take(budget + 1), &mut out)
                .map_err(|e| format!("entry `{name}`: {e}"))?;
            if copied > budget {
                return Err(format!("it unpacks to more than {MAX_UNPACKED} bytes"));
            }
            budget -= copied;
        }
        Ok(unpacked)
    }
}

impl Drop for Unpacked {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
