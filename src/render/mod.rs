//! The wgpu renderer (no egui): GPU meshes, pipelines, the camera, offscreen render and read-back.
