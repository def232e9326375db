//! `include/chebrdf.h` is what cbindgen makes of `src/lib.rs` now: a changed signature
//! without a regenerated header fails here. `CHEBRDF_BLESS=1` rewrites the header instead.

use std::path::Path;

#[test]
fn header_is_cbindgens_output() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_config(cfg)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen parses src/lib.rs")
        .write(&mut out);
    let path = dir.join("include/chebrdf.h");
    if std::env::var_os("CHEBRDF_BLESS").is_some() {
        std::fs::write(&path, &out).unwrap();
    }
    let have = std::fs::read(&path).unwrap_or_default();
    assert!(
        have == out,
        "include/chebrdf.h is stale: run CHEBRDF_BLESS=1 cargo test -p chebrdf-capi --test header"
    );
}
