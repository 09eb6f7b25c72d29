//! Embeds the bundled studies, models and the data the studies read (`studies/`,
//! `models/`, `data/boucwen/` of the repository) in the library, so that
//! `seatdyn study NAME` works from an installed binary wherever the checkout went.

use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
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
            let _ =
                writeln!(list, "    ({:?}, include_bytes!({:?})),", format!("{dir}/{name}"), abs.display().to_string());
        }
    }
    list.push_str("];\n");
    let out = Path::new(&std::env::var("OUT_DIR").expect("OUT_DIR")).join("bundle.rs");
    std::fs::write(out, list).expect("write bundle.rs");
}
