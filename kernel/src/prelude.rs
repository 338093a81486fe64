//! The types an embedder needs to build a grid and render a scene into its own buffers:
//! `use fuji_kernel::prelude::*;`.

pub use crate::Vec3;
pub use crate::accel::Accel;
pub use crate::camera::{Camera, CameraError};
pub use crate::grid::{Cell, Grid, GridError, GridLevel, GridParams, GridStorage};
pub use crate::light::Light;
pub use crate::material::Material;
pub use crate::ray::Ray;
pub use crate::render::{RenderError, render_tile};
pub use crate::scene::{Scene, SceneError, Settings, Shading};
pub use crate::tile::{Tile, tiles};
pub use crate::triangle::{Hit, Triangle};
