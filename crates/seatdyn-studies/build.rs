//! Embeds the bundled studies, models and the data the studies read (`studies/`,
//! `models/`, `data/boucwen/` of the repository) in the library, so that
//! `seatdyn study NAME` works from an installed binary wherever the checkout went.

use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    // The bundle's digest, over every path and its contents: it names the folder the
    // bundle is written to, so a changed bundle never reuses an old folder.
    let mut digest = Sha256::new();
    let mut list = String::from("/// The bundled files: (path relative to the bundle's root, contents).\npub static FILES: &[(&str, &[u8])] = &[\n");
    for dir in ["studies", "models", "data/boucwen"] {
        let d = root.join(dir);
        println!("cargo:rerun-if-changed={}", d.display());
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        let mut names: Vec<_> = entries.flatten().map(|e| e.path()).filter(|p| p.is_file()).collect();
        names.sort();
        for p in names {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            let abs = p.canonicalize().unwrap_or(p.clone());
            digest.update(format!("{dir}/{name}\0").as_bytes());
            digest.update(std::fs::read(&abs).expect("read a bundled file"));
            let _ =
                writeln!(list, "    ({:?}, include_bytes!({:?})),", format!("{dir}/{name}"), abs.display().to_string());
        }
    }
    list.push_str("];\n");
    let tag: String = digest.finalize()[..6].iter().map(|b| format!("{b:02x}")).collect();
    let _ = writeln!(list, "/// The first 12 hex digits of the bundle's SHA-256.\npub const DIGEST: &str = {tag:?};");
    let out = Path::new(&std::env::var("OUT_DIR").expect("OUT_DIR")).join("bundle.rs");
    std::fs::write(out, list).expect("write bundle.rs");
}
