//! The PLY loader (ASCII, binary little and big endian): a mesh or a `FileError`, never a panic, and
//! no allocation beyond what the file's bytes can fill (libFuzzer's `-rss_limit_mb` catches that).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    common::load_as("scan.ply", data);
});
