//! The OBJ loader (+ MTL): any bytes give a mesh or a `FileError` naming the file, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    common::load_as("scan.obj", data);
});
