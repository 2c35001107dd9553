//! The glTF loader: bytes starting with `glTF` are read as a `.glb` container, anything else as `.gltf`
//! JSON, so one corpus covers both. A mesh or a `FileError`, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let name = if data.starts_with(b"glTF") {
        "scan.glb"
    } else {
        "scan.gltf"
    };
    common::load_as(name, data);
});
