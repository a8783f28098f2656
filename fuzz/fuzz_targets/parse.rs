//! Any bytes, as (lossy) UTF-8, through the scene parser: it must return and never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let src = String::from_utf8_lossy(data);
    let _ = raytracer::scene::parse_str(&src, Path::new("fuzz.txt"));
});
