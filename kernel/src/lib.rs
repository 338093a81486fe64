//! # fuji-kernel
//!
//! The deterministic heart of the fuji ray tracer. Every computation whose result reaches a pixel
//! lives here: sampling, camera rays, ray–triangle intersection, acceleration, shading, tile
//! rendering and the sRGB encoding of the final value.
//!
//! ## Design
//! - `#![no_std]`, no allocator, no `unsafe`. Storage is always a slice the caller owns, so the
//!   kernel runs unchanged on a Cortex-M4F (`thumbv7em-none-eabihf`) and on a workstation.
//! - **Bit-reproducible.** A render is a pure function of (scene, settings, seed). Transcendental
//!   functions come from `libm` (also through glam's `libm` feature), never from the platform, and
//!   nothing uses fused multiply-add. Randomness is counter based ([`rng`]): every random number is a
//!   hash of (seed, pixel, sample, dimension), so the order in which tiles or threads run cannot
//!   change a bit.
//! - **No panics on any input.** Bad input yields a miss, a black sample or an error value
//!   ([`render::RenderError`], [`scene::SceneError`], [`camera::CameraError`]).
//! - **Exact oracles stay.** [`brute`] intersects every triangle; faster accelerators must return
//!   the very same hit (same triangle, bit-identical `t` and barycentrics), with ties on `t` broken
//!   by the lower triangle index ([`triangle::Hit::is_closer_than`]).
//!
//! ## Map
//! - [`rng`], [`sampler`]: counter-based random numbers, stratified and jittered sample patterns,
//!   and the one place every random key and dimension is assigned.
//! - [`ray`], [`aabb`], [`basis`], [`offset`], [`disc`]: geometric building blocks, and the evenly
//!   spread disc table of ball lights and lenses.
//! - [`triangle`], [`brute`], [`accel`]: watertight intersection and the closest/any-hit queries.
//! - [`grid`], [`overlap`], [`primitives`]: the Fuji grid, the cell tests it is filled by, and
//!   what it needs of the (static or moving) triangles it holds.
//! - [`motion`]: motion blur of deforming triangles — keys, splines, bounding spheres, swept
//!   prisms.
//! - [`camera`], [`material`], [`light`], [`scene`], [`tile`], [`render`]: the renderer's inputs
//!   and the rendering of a tile; [`casters`]: for a light, the triangles that can block its
//!   shadow rays.
//! - [`raster`]: the scanline pass for primary visibility.
//! - [`shade`], [`integrator`], `path` (feature `path`), [`photon`], [`photon_tracing`]: the ray
//!   tracer, the choice of integrator, the reference path tracer, photon maps and the tracing that
//!   fills them, sharing [`media`] (nested
//!   indices), [`scatter`] (reflection, gloss, diffuse directions) and [`fresnel`].
//! - [`shapes`], [`transform`], [`normals`]: built-in primitives, object transforms and vertex
//!   normals, so that geometry is produced by the same bits everywhere.
//! - [`srgb`], [`stats`]: output encoding and ray counters.
//! - [`prelude`]: the types an embedder needs to render a scene.
//!
//! ## Example
//! A grey floor under one light, rendered into a buffer the caller owns:
//! ```
//! use fuji_kernel::{Vec3, accel::Accel, camera::Camera, light::Light, material::Material};
//! use fuji_kernel::render::{Tile, render_tile};
//! use fuji_kernel::scene::{Scene, Settings, Shading};
//! use fuji_kernel::shapes::quad;
//!
//! let floor = quad();
//! let shading = [Shading::flat(0); 2];
//! let materials = [Material::DEFAULT];
//! let lights = [Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::splat(4.0))];
//! let settings = Settings { width: 4, height: 4, spp: 2, seed: 1, max_depth: 0, ..Settings::DEFAULT };
//! let camera = Camera::look_at(Vec3::new(0.0, 1.0, 0.01), Vec3::ZERO, Vec3::Y, 40.0, 4, 4, [0.0, 0.0])
//!     .unwrap();
//! let scene = Scene::new(&floor, &shading, &materials, &lights, camera, settings, Accel::Brute).unwrap();
//!
//! let tile = Tile { x: 0, y: 0, width: 4, height: 4 };
//! let mut rgb = [0.0f32; 4 * 4 * 3];
//! let stats = render_tile(&scene, tile, &mut rgb).unwrap();
//! assert_eq!(stats.camera, 4 * 4 * 2);
//! assert!(rgb.iter().all(|&v| v > 0.0)); // every pixel sees the lit floor
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs, rustdoc::broken_intra_doc_links)]
// `!(x > 0.0)` is how the kernel says "unless x is a number above zero": the negation is what makes
// NaN take the safe branch, which `x <= 0.0` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod aabb;
pub mod accel;
pub mod basis;
pub mod brute;
pub mod camera;
pub mod casters;
mod contact;
pub mod disc;
pub mod final_gather;
pub mod fresnel;
pub mod grid;
pub mod integrator;
pub mod light;
pub mod material;
pub mod media;
pub mod motion;
pub mod normals;
pub mod offset;
pub mod overlap;
#[cfg(feature = "path")]
pub mod path;
pub mod photon;
pub mod photon_tracing;
pub mod prelude;
pub mod primitives;
pub mod raster;
pub mod ray;
pub mod render;
pub mod rng;
pub mod sampler;
pub mod scatter;
pub mod scene;
pub mod shade;
pub mod shapes;
pub mod srgb;
pub mod stats;
pub mod tile;
pub mod transform;
pub mod triangle;

pub use glam::Vec3;

/// This kernel's version: part of every cache key of results it computed.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
