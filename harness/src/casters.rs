//! Grids of the lights' shadow casters ([`fuji_kernel::casters`]): for each of the first
//! lights, the static triangles that can block its shadow rays, copied into the walk's order
//! with a grid of their own. A light whose casters would be nearly all the triangles gets none,
//! and neither does one they would not fit the build's memory for, one whose casters are many
//! more than its shadow rays could pay for, nor any light of a scene without static triangles:
//! the image is the same, only slower.

use crate::accel::BuiltGrid;
use crate::memory::{self, Budget};
use crate::ordered::BuiltOrdered;
use fuji_kernel::aabb::Aabb;
use fuji_kernel::casters::{Casting, LightCasters, MAX_LIGHTS};
use fuji_kernel::grid::GridParams;
use fuji_kernel::light::Light;
use fuji_kernel::motion::Frame;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// A light gets casters when they are at most this share of the static triangles.
const MAX_SHARE: f64 = 7.0 / 8.0;

/// All lights' casters together are at most this many times the static triangles: a scene of
/// many lights holds at most two more copies of its triangles and their grids.
const MAX_COPIES: f64 = 2.0;

/// Casters at most this many are always built: their grid takes milliseconds.
const ALWAYS: usize = 100_000;

/// More casters are built only for at least this many shadow rays each, as the render's camera
/// samples count them: a grid costs about half a microsecond a triangle to build, and saves a
/// shadow ray a few tens of nanoseconds, so a quick preview of a large scene does without.
const RAYS_PER_CASTER: f64 = 8.0;

/// How far the origins' box is grown past the geometry, as a share of its largest coordinate
/// and in absolute terms: shadow rays start a few hundred units in the last place off their
/// surface ([`fuji_kernel::offset`]).
const GROWTH: f32 = 1.0 / 4096.0;

/// One light's casters and their grid.
#[derive(Clone, Debug)]
pub struct BuiltCasters {
    /// The light's index in the scene.
    pub light: u32,
    value: Light,
    origins: Aabb,
    /// The grid over the casters.
    pub grid: BuiltOrdered,
    /// Milliseconds spent choosing the casters.
    pub choose_ms: f64,
}

/// What `--stats` reports about a light's casters.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CastersStats {
    /// The light's index in the scene.
    pub light: u32,
    /// The static triangles that can block its shadow rays.
    pub triangles: usize,
    /// Their grid's references per caster.
    pub refs_per_triangle: f64,
    /// The bytes the grid and the copy hold.
    pub bytes: u64,
    /// Milliseconds spent choosing them and building their grid.
    pub build_ms: f64,
}

impl BuiltCasters {
    /// The casters of the first [`MAX_LIGHTS`] lights over `triangles` (the static ones), for
    /// shadow rays from `origins`, each grid built with `params` within `budget`, for a render
    /// of `samples` camera samples: those lights that pass the share, fit and, when they are
    /// many, have the rays to pay for them.
    pub fn build_all(
        triangles: &[Triangle],
        lights: &[Light],
        origins: Aabb,
        params: &GridParams,
        budget: Budget,
        samples: f64,
    ) -> Vec<Self> {
        let mut out = Vec::new();
        let mut budget = budget;
        let mut left = MAX_COPIES * triangles.len() as f64;
        for (light, index) in lights.iter().zip(0u32..).take(MAX_LIGHTS) {
            // A ball casts its shadow rays at every shading point; a point light one.
            let rays = samples
                * f64::from(if light.is_point() {
                    1
                } else {
                    light.shadow_rays
                });
            let worth = (rays / RAYS_PER_CASTER).max(ALWAYS as f64);
            let room = left.min(worth);
            let built = Self::build(triangles, light, index, origins, params, budget, room);
            if let Some(casters) = built {
                budget = budget.with(casters.grid.bytes_held());
                left -= casters.grid.triangle_count() as f64;
                out.push(casters);
            }
        }
        out
    }

    /// The casters of `light`, if they are at most [`MAX_SHARE`] of `triangles` and `room`, and
    /// fit `budget`.
    fn build(
        triangles: &[Triangle],
        light: &Light,
        index: u32,
        origins: Aabb,
        params: &GridParams,
        budget: Budget,
        room: f64,
    ) -> Option<Self> {
        if triangles.is_empty() {
            return None;
        }
        let start = Instant::now();
        let casting = Casting::new(light, &origins)?;
        let count = triangles
            .par_iter()
            .filter(|t| casting.can_block(t))
            .count();
        if count as f64 > (MAX_SHARE * triangles.len() as f64).min(room) {
            return None;
        }
        // The copy, and about what a grid over as many triangles takes: checked before it is made.
        budget
            .check(
                "a light's casters",
                memory::bytes_of::<Triangle>(count).saturating_mul(4),
            )
            .ok()?;
        let chosen: Vec<Triangle> = triangles
            .par_iter()
            .filter(|t| casting.can_block(t))
            .copied()
            .collect();
        let choose_ms = start.elapsed().as_secs_f64() * 1e3;
        let what = format!("light {index}'s casters");
        let grid = BuiltOrdered::build_within(&chosen, params, &what, budget).ok()?;
        Some(Self {
            light: index,
            value: *light,
            origins,
            grid,
            choose_ms,
        })
    }

    /// The kernel's view, for [`fuji_kernel::scene::Scene::with_casters`].
    pub fn casters(&self) -> LightCasters<'_> {
        // An ordered grid answers from its own copy of the triangles, not from the slice.
        LightCasters::new(self.value, self.origins, &[], self.grid.accel())
    }

    /// Statistics for `--stats`.
    pub fn stats(&self) -> CastersStats {
        let triangles = self.grid.triangle_count();
        let grid = self.grid.stats(triangles);
        CastersStats {
            light: self.light,
            triangles,
            refs_per_triangle: grid.refs_per_triangle,
            bytes: self.grid.bytes_held(),
            build_ms: self.choose_ms + self.grid.build_ms(),
        }
    }
}

/// The box shadow rays start in: that of `triangles`, of the boxes of `moving`'s levels and of
/// `frames` (the objects walked in a rest pose, at every time), grown past the surface offsets.
/// Empty when there is no finite geometry.
pub fn origins_of(triangles: &[Triangle], moving: Option<&BuiltGrid>, frames: &[Frame]) -> Aabb {
    let mut b = triangles
        .iter()
        .filter(|t| t.is_finite())
        .flat_map(|t| t.v)
        .fold(Aabb::EMPTY, Aabb::grow);
    let levels = moving.map_or(&[][..], |g| g.grid().levels());
    let boxes = levels
        .iter()
        .map(|l| l.bounds)
        .chain(frames.iter().map(|f| f.bounds));
    for bounds in boxes {
        if bounds.min.is_finite() && bounds.max.is_finite() {
            b = b.union(bounds);
        }
    }
    if b.is_empty() {
        return Aabb::EMPTY;
    }
    let size = b.min.abs().max(b.max.abs()).max_element();
    let grow = Vec3::splat(size * GROWTH + GROWTH);
    Aabb::new(b.min - grow, b.max + grow)
}
