//! # fuji-harness
//!
//! The `std` side of fuji. It reads scene files and meshes, builds the kernel's flat scene, renders
//! tiles in parallel, writes images and statistics, and compares images. It computes nothing that
//! reaches a pixel: every such number comes from `fuji-kernel`, so a render here is bit-identical
//! to one on any other target.
//!
//! - [`format`](mod@format): the TOML scene format (serde), with positions for every error.
//! - [`accel`]: the Fuji grid built in harness-owned storage, and its statistics; [`casters`]:
//!   the grids of each light's shadow casters.
//! - [`build`]: from a parsed scene to the kernel's triangles, shading, materials and lights.
//! - [`interrupt`]: the signal handler that deletes unfinished atomic writes' temporary files.
//! - [`input`]: input files read with bounds: regular files only, sizes checked first.
//! - [`ply`]: PLY meshes (ASCII and binary) into the same meshes as OBJ files.
//! - [`mesh`]: Wavefront OBJ loading through `tobj`, checked.
//! - [`render`]: parallel tile rendering with `rayon` and an `indicatif` progress bar.
//! - [`busy`]: a line on the terminal for a build step that takes over a second.
//! - [`memory`]: large buffers allocated fallibly, an error line instead of an abort.
//! - [`image`]: PNG and OpenEXR files, written atomically.
//! - [`compare`]: image differences and heat-map diff images.
//! - [`outputs`]: output paths checked before the work: writable, and never an input.
//! - [`region`], [`part`], [`merge`], [`farm`]: render farms: regions and balanced pieces of
//!   the image, the EXR part files they are written to, their merge into the full image, and
//!   array jobs for Slurm.
//! - [`rays`]: `fuji rays`, ray queries from a NumPy array to an NPZ archive.
//! - [`stats`]: the `--stats` JSON report.
//! - [`study`]: the workloads shared by benchmarks and studies.
//! - [`sweep`], [`knobs`], [`pareto`], [`plot`]: `fuji study`, the speed–accuracy trade measured:
//!   knob combinations against a cached reference, a CSV and a plot with the Pareto front.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod accel;
pub mod build;
pub mod busy;
pub mod casters;
pub mod compare;
pub mod error;
pub mod farm;
pub mod format;
pub mod image;
pub mod input;
pub mod interrupt;
pub mod knobs;
pub mod memory;
pub mod merge;
pub mod mesh;
pub mod ordered;
pub mod outputs;
pub mod pareto;
pub mod part;
pub mod photons;
pub mod plot;
pub mod ply;
pub mod rays;
pub mod region;
pub mod render;
pub mod stats;
pub mod study;
pub mod sweep;

pub use error::{Error, Result};

/// The built-in default scene, the one `fuji render` uses without a scene file and that
/// `fuji example` prints.
pub const DEFAULT_SCENE: &str = include_str!("default_scene.toml");
