//! Pool experiment images to the paper's findings (Section III, Figures 5–9; docs/model.md §7, §9):
//! the apparent contrast of each image from its target/background mask, contrast-vs-distance
//! curves, detection distance and depth of field per configuration, and the field of view from
//! a striped board. Plain numbers in, plain numbers out: no physics here.
#![deny(missing_docs)]

pub mod curve;
pub mod fov;
pub mod manifest;
pub mod measure;
