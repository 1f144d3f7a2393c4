//! Compiles the shipped model bundle (`data/models`, the study of the shipped dataset) into
//! the library, so that `granclust predict` and Python's `load_models()` answer without a clone
//! beside them (an installed binary or wheel whose clone was moved or deleted).
//! `shipped_models.rs` in OUT_DIR holds `SHIPPED_FILES`, the bundle's JSON files as (name,
//! bytes); empty when the folder is absent (a build outside the repository), and a bundle must
//! then be named.

use std::path::PathBuf;

fn main() {
    let root = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let models = root.join("../../data/models");
    println!("cargo:rerun-if-changed={}", models.display());
    let mut files: Vec<PathBuf> = std::fs::read_dir(&models)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "json"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    let has_manifest = files.iter().any(|p| p.ends_with("manifest.json"));
    let entries: Vec<String> = files
        .iter()
        .filter(|_| has_manifest)
        .map(|p| {
            println!("cargo:rerun-if-changed={}", p.display());
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            let path = p.canonicalize().unwrap_or_else(|_| p.clone());
            format!(
                "    ({name:?}, include_bytes!({:?})),\n",
                path.display().to_string()
            )
        })
        .collect();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo"));
    let code = format!(
        "/// The shipped bundle's files, compiled in by build.rs.\npub static SHIPPED_FILES: &[(&str, &[u8])] = &[\n{}];\n",
        entries.concat()
    );
    std::fs::write(out.join("shipped_models.rs"), code).expect("OUT_DIR is writable");
}
