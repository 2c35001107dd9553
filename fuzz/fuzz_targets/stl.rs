//! The STL loader (binary and ASCII, and binary files whose header says "solid"): a mesh or a
//! `FileError`, never a panic, and no allocation beyond what the file's bytes can fill.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    common::load_as("scan.stl", data);
});
