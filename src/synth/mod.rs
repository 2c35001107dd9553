//! Synthetic scans with exact ground truth (tests, demos, benchmarks): a different person from the same
//! parametric face family as the generic, sampled densely, with scanner artefacts on request.
