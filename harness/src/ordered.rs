//! The grid over the static triangles, built over a copy of them in the order a walk meets them
//! ([`fuji_kernel::grid::order`]): the same answers, in the scene's indices, with fewer misses
//! of the cache on rays that scatter.

use crate::accel::{BuiltGrid, GridStats};
use crate::error::{Error, Result};
use crate::memory::{self, Budget};
use fuji_kernel::accel::Accel;
use fuji_kernel::grid::order::{Ordered, OrderedMut, fill_keys, fill_ordered};
use fuji_kernel::grid::{GridParams, OrderedGrid};
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use rdst::RadixSort;
use std::time::Instant;

/// A grid over triangles copied into the walk's order, and the copy.
#[derive(Clone, Debug)]
pub struct BuiltOrdered {
    /// The grid, over the copy.
    pub grid: BuiltGrid,
    triangles: Vec<Triangle>,
    index: Vec<u32>,
    normals: Vec<Vec3>,
    /// Milliseconds spent ordering and copying the triangles.
    pub order_ms: f64,
}

impl BuiltOrdered {
    /// Copies `triangles` into the walk's order and builds the grid `name` over the copy, within
    /// `budget`: the copy, its sort keys and the sort's scratch while it is made, and then the
    /// grid.
    pub fn build_within(
        triangles: &[Triangle],
        params: &GridParams,
        name: &str,
        budget: Budget,
    ) -> Result<Self> {
        let start = Instant::now();
        let n = triangles.len();
        let copy = memory::bytes_of::<Triangle>(n)
            + memory::bytes_of::<u32>(n)
            + memory::bytes_of::<Vec3>(n);
        // The keys, and as many again for the radix sort's scratch.
        let keys_bytes = memory::bytes_of::<u64>(n).saturating_mul(2);
        budget
            .check(
                &format!("{name}'s copy of the triangles"),
                copy.saturating_add(keys_bytes),
            )
            .map_err(Error::Render)?;
        let mut keys = memory::zeroed::<u64>(n, "the triangles' order")?;
        if !fill_keys(triangles, &mut keys) {
            return Err(Error::Render(format!(
                "{name}: {n} triangles are more than a grid can index"
            )));
        }
        // The keys are distinct, so any sort gives the one order: a radix sort, on all threads.
        keys.radix_sort_unstable();
        let mut index = memory::zeroed::<u32>(n, "the triangles' order")?;
        let mut ordered = memory::filled(
            n,
            Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO),
            "the ordered triangles",
        )?;
        let mut normals = memory::filled(n, Vec3::ZERO, "the ordered triangles' normals")?;
        let out = OrderedMut {
            index: &mut index,
            triangles: &mut ordered,
            normals: &mut normals,
        };
        if !fill_ordered(triangles, &keys, out) {
            return Err(Error::Render(format!(
                "{name}: the triangles' order is invalid"
            )));
        }
        drop(keys);
        let order_ms = start.elapsed().as_secs_f64() * 1e3;
        let grid = BuiltGrid::build_within(ordered.as_slice(), params, name, budget.with(copy))?;
        Ok(Self {
            grid,
            triangles: ordered,
            index,
            normals,
            order_ms,
        })
    }

    /// The accelerator: the grid over the copy, answering in the scene's indices.
    pub fn accel(&self) -> Accel<'_> {
        Accel::Ordered(self.ordered())
    }

    /// The kernel's ordered grid.
    pub fn ordered(&self) -> OrderedGrid<'_> {
        let copy = Ordered {
            index: &self.index,
            triangles: &self.triangles,
            normals: &self.normals,
        };
        OrderedGrid::new(self.grid.grid(), copy)
    }

    /// The bytes the grid and the copy hold.
    pub fn bytes_held(&self) -> u64 {
        self.grid.bytes_held()
            + memory::bytes_of::<Triangle>(self.triangles.capacity())
            + memory::bytes_of::<u32>(self.index.capacity())
            + memory::bytes_of::<Vec3>(self.normals.capacity())
    }

    /// The triangles copied.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The bytes of the copy, its index and its normals.
    pub fn copy_bytes(&self) -> usize {
        std::mem::size_of_val(self.triangles.as_slice())
            + std::mem::size_of_val(self.index.as_slice())
            + std::mem::size_of_val(self.normals.as_slice())
    }

    /// The grid's statistics for `--stats`, its build time counting the ordering.
    pub fn stats(&self, triangles: usize) -> GridStats {
        let stats = self.grid.stats(triangles);
        GridStats {
            build_ms: self.build_ms(),
            ..stats
        }
    }

    /// Milliseconds spent ordering the triangles and building the grid.
    pub fn build_ms(&self) -> f64 {
        self.order_ms + self.grid.count_ms + self.grid.fill_ms
    }
}
