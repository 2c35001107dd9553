//! Bounding-volume hierarchy over a mesh's triangles (obvhs).
