//! Bakes Blender's AgX LUT at compile time (see `src/color/agx.rs`): evaluates the AgX
//! formation formula on the 57³ grid and writes it to `$OUT_DIR/agx_lut.bin` as little-endian
//! f32 (r, g, b, 0 pad) per entry, red fastest, which the library embeds with `include_bytes!`.
//! Done at run time this cost ~40 ms of wall time at the start of every AgX encode.

// The library's copy of the formula; it uses only std and glam so that it compiles here too.
// The items only the library needs (`config_709_to_egamut`) are unused here.
#[allow(dead_code)]
#[path = "src/color/agx_formula.rs"]
mod agx_formula;

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    link_denoiser();
    println!("cargo:rerun-if-changed=src/color/agx_formula.rs");
    let table = agx_formula::table();
    // r, g, b and a zero pad lane, the layout of the library's `Vec3A` entries.
    let bytes: Vec<u8> = table
        .iter()
        .flat_map(|&[r, g, b]| [r, g, b, 0.0])
        .flat_map(f32::to_le_bytes)
        .collect();
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("agx_lut.bin");
    std::fs::write(&out, bytes).unwrap_or_else(|e| panic!("writing {}: {e}", out.display()));
}

/// The `denoise` build links libOpenImageDenoise from `$OIDN_DIR/lib` (the `oidn` crate's
/// build script finds it there); the binaries get that directory as their run path, so that
/// they start without `LD_LIBRARY_PATH`. Elsewhere the library must be on the loader's path.
fn link_denoiser() {
    println!("cargo:rerun-if-env-changed=OIDN_DIR");
    if std::env::var_os("CARGO_FEATURE_DENOISE").is_none() {
        return;
    }
    let unix = std::env::var("CARGO_CFG_TARGET_FAMILY").is_ok_and(|f| f == "unix");
    if let (true, Some(dir)) = (unix, std::env::var_os("OIDN_DIR").filter(|d| !d.is_empty())) {
        let lib = PathBuf::from(dir).join("lib");
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib.display());
    }
}
