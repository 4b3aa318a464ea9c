//! Fingerprints the science's source, every crate of it, so that results
//! journaled by one build are never reused by another (see
//! `experiments::BUILD_FINGERPRINT`). It reads every `.rs` and `.toml` file
//! under `experiments/` (each crate's source and manifest, the embedded
//! manifests), leaving out tests, benchmarks and build output, so a crate
//! added under `experiments/` is covered without naming it here.

use std::path::{Path, PathBuf};

/// Directories whose files cannot change a result.
const SKIPPED: &[&str] = &["target", "tests", "benches"];

fn visit(dir: &Path, files: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if !name.starts_with('.') && !SKIPPED.contains(&name.as_str()) {
                println!("cargo:rerun-if-changed={}", path.display());
                visit(&path, files);
            }
        } else if name.ends_with(".rs") || name.ends_with(".toml") {
            files.push(path);
        }
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    println!("cargo:rerun-if-changed={}", root.display());
    visit(root, &mut files);
    files.sort();
    // FNV-1a 64 over every file's relative path and bytes.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for &b in bytes {
            hash = (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        feed(
            f.strip_prefix(root)
                .unwrap_or(f)
                .to_string_lossy()
                .as_bytes(),
        );
        feed(&std::fs::read(f).unwrap_or_default());
    }
    println!("cargo:rustc-env=GAITFARM_SCIENCE_FINGERPRINT={hash:016x}");
}
