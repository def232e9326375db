//! Build script: searches the coefficient table's interval ends `b(n)` for the default
//! tolerance once, so that building the default design at run time only reads them
//! (src/device/coeffs/built.rs says why and how it stays in step with the code).
//!
//! It compiles `src/device/coeffs/` itself, unchanged, as its own module: the search that
//! runs here is the very code the library runs. That module tree needs only
//! `crate::{Error, Result}` from the crate, given below with the one variant it builds, and
//! the golden-section search `crate::hw::search` (src/hw/search.rs, compiled here as well).

#[allow(dead_code, unused_imports)]
#[path = "src/device/coeffs/mod.rs"]
mod coeffs;

/// `crate::hw::search` (src/hw/search.rs), at the path the coefficient fits name it by.
#[path = "src/hw"]
mod hw {
    #[allow(dead_code)]
    pub mod search;
}

/// The crate's error (src/error.rs), reduced to the variant `coeffs` constructs.
#[derive(Debug)]
#[allow(dead_code)]
enum Error {
    Coeffs { n: u32, msg: String },
}

type Result<T> = std::result::Result<T, Error>;

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed=src/device/coeffs");
    println!("cargo::rerun-if-changed=src/hw/search.rs");
    // A cross build stores nothing: the target's `cos` may round differently from the
    // host's, and then the ends searched here would not be the ones the target finds.
    if std::env::var("HOST").ok() != std::env::var("TARGET").ok() {
        return;
    }
    let src = coeffs::built::source().unwrap_or_else(|e| {
        panic!("the interval-end search failed at the default tolerance: {e:?}")
    });
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    std::fs::write(out.join("interval_ends.rs"), src)
        .unwrap_or_else(|e| panic!("writing {}: {e}", out.join("interval_ends.rs").display()));
    println!("cargo::rustc-cfg=chebrdf_built_ends");
}
