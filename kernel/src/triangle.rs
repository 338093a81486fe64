//! Watertight ray–triangle intersection.
//!
//! The algorithm of Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection" (JCGT 2013).
//! The ray is sheared so that it runs along +z from the origin; the triangle's vertices are
//! transformed alike, and the 2D edge functions `U, V, W` at the origin decide the hit. Because an
//! edge function depends only on the edge's two vertices (evaluated in the same order from either
//! side), a ray through a shared edge or vertex hits at least one of the adjacent triangles: a
//! closed mesh has no cracks. Edge functions that come out exactly zero are recomputed in `f64`,
//! which is exact for products of `f32`.
//!
//! Degenerate triangles (zero area seen along the ray, or an exactly zero geometric normal) and
//! rays in a triangle's plane report no hit; non-finite input reports no hit. A reported hit always has a finite `t` inside the ray's
//! open interval and barycentrics in `[0, 1]`.

use crate::ray::Ray;
use glam::Vec3;

/// A triangle given by its three vertices; its front side is the one from which they appear
/// counter-clockwise, the side `(v1 - v0) × (v2 - v0)` points to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The vertices.
    pub v: [Vec3; 3],
}

impl Triangle {
    /// The triangle of the given vertices.
    pub const fn new(v0: Vec3, v1: Vec3, v2: Vec3) -> Self {
        Self { v: [v0, v1, v2] }
    }

    /// The unnormalized geometric normal `(v1 - v0) × (v2 - v0)` (twice the area in length).
    pub fn normal(&self) -> Vec3 {
        (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0])
    }

    /// The point of barycentric coordinates `b` (weights of `v0`, `v1`, `v2`).
    pub fn point(&self, b: [f32; 3]) -> Vec3 {
        self.v[0] * b[0] + self.v[1] * b[1] + self.v[2] * b[2]
    }

    /// Whether every coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.v.iter().all(|v| v.is_finite())
    }
}

/// Which side of a triangle a ray hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Facing {
    /// The ray arrived against the geometric normal.
    Front,
    /// The ray arrived along the geometric normal.
    Back,
}

/// Where a ray meets a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter, in units of the ray's direction.
    pub t: f32,
    /// Barycentric weights of `v0`, `v1`, `v2`; each in `[0, 1]`.
    pub b: [f32; 3],
    /// The side that was hit.
    pub facing: Facing,
    /// The index of the triangle in its slice.
    pub index: u32,
}

impl Hit {
    /// The total order of hits along a ray: smaller `t` first, equal `t` broken by the lower
    /// triangle index, so the closest hit never depends on the order triangles were visited in.
    pub fn is_closer_than(&self, other: &Hit) -> bool {
        self.t < other.t || (self.t == other.t && self.index < other.index)
    }
}

/// The axis permutation `(kx, ky, kz)` of a sheared ray, as a type, so that the per-triangle
/// permutation is a perfectly predicted branch on register values instead of indexed memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Axes {
    Xyz,
    Xzy,
    Yxz,
    Yzx,
    Zxy,
    Zyx,
}

impl Axes {
    fn of(kx: usize, ky: usize, kz: usize) -> Self {
        match (kx, ky, kz) {
            (0, 1, _) => Axes::Xyz,
            (0, 2, _) => Axes::Xzy,
            (1, 0, _) => Axes::Yxz,
            (1, 2, _) => Axes::Yzx,
            (2, 0, _) => Axes::Zxy,
            _ => Axes::Zyx,
        }
    }

    #[inline(always)]
    fn permute(self, v: Vec3) -> Vec3 {
        match self {
            Axes::Xyz => v,
            Axes::Xzy => Vec3::new(v.x, v.z, v.y),
            Axes::Yxz => Vec3::new(v.y, v.x, v.z),
            Axes::Yzx => Vec3::new(v.y, v.z, v.x),
            Axes::Zxy => Vec3::new(v.z, v.x, v.y),
            Axes::Zyx => Vec3::new(v.z, v.y, v.x),
        }
    }
}

/// The per-ray part of the watertight test, computed once and reused for every triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearedRay {
    origin: Vec3,
    axes: Axes,
    sx: f32,
    sy: f32,
    sz: f32,
    tmin: f32,
    tmax: f32,
    cull_back: bool,
    dir: Vec3,
    time: f32,
}

impl ShearedRay {
    /// Prepares `ray` for intersection.
    pub fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let a = d.abs();
        // The dominant axis; ties (and NaN) resolve to the lowest axis index.
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Swapping keeps the winding, so the sign of the determinant tells the side.
        if d[kz] < 0.0 {
            core::mem::swap(&mut kx, &mut ky);
        }
        Self {
            origin: ray.origin,
            axes: Axes::of(kx, ky, kz),
            sx: d[kx] / d[kz],
            sy: d[ky] / d[kz],
            sz: 1.0 / d[kz],
            tmin: ray.tmin,
            tmax: ray.tmax,
            cull_back: ray.cull_back,
            dir: d,
            time: ray.time,
        }
    }

    /// The intersection of the prepared ray with `tri`, tagged with `index`.
    #[inline(always)]
    pub fn intersect(&self, tri: &Triangle, index: u32) -> Option<Hit> {
        self.intersect_with_normal(tri, tri.normal(), index)
    }

    /// [`ShearedRay::intersect`] of a triangle whose [`Triangle::normal`] is known (stored
    /// beside it, say): `normal` must be those bits, and the hit is then the same.
    #[inline(always)]
    pub fn intersect_with_normal(&self, tri: &Triangle, normal: Vec3, index: u32) -> Option<Hit> {
        // A culling ray misses a triangle it would meet from behind whatever the rest says, and
        // this is the cheaper half of the test (every other outcome is a miss too, so the order
        // of the two changes no answer); shadow rays leaving a surface meet mostly such sides.
        if self.cull_back && !(normal.dot(self.dir) < 0.0) {
            return None;
        }
        // Vertices relative to the origin, their axes permuted to (kx, ky, kz).
        let a = self.axes.permute(tri.v[0] - self.origin);
        let b = self.axes.permute(tri.v[1] - self.origin);
        let c = self.axes.permute(tri.v[2] - self.origin);
        let ax = a.x - self.sx * a.z;
        let ay = a.y - self.sy * a.z;
        let bx = b.x - self.sx * b.z;
        let by = b.y - self.sy * b.z;
        let cx = c.x - self.sx * c.z;
        let cy = c.y - self.sy * c.z;
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // Non-short-circuit `|` and `&`: one branch on the outcome, which is nearly always the
        // same, rather than one per sign, which is not.
        if (u == 0.0) | (v == 0.0) | (w == 0.0) {
            let (ax, ay, bx, by, cx, cy) = (
                f64::from(ax),
                f64::from(ay),
                f64::from(bx),
                f64::from(by),
                f64::from(cx),
                f64::from(cy),
            );
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        if ((u < 0.0) | (v < 0.0) | (w < 0.0)) & ((u > 0.0) | (v > 0.0) | (w > 0.0)) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let az = self.sz * a.z;
        let bz = self.sz * b.z;
        let cz = self.sz * c.z;
        let t_scaled = u * az + v * bz + w * cz;
        let inv = 1.0 / det;
        let mut t = t_scaled * inv;
        if !t_scaled.is_finite() {
            // Far from the origin (coordinates past about 1e12) the scaled distance, a cubic in
            // the coordinates, overflows f32 although the distance itself does not: compute it
            // in f64. Only rays that would otherwise miss take this path.
            let scaled = f64::from(u) * f64::from(az)
                + f64::from(v) * f64::from(bz)
                + f64::from(w) * f64::from(cz);
            t = (scaled / f64::from(det)) as f32;
        }
        // Written so that a NaN `t` fails.
        if !(t > self.tmin && t < self.tmax && t.is_finite()) {
            return None;
        }
        let bary = [
            (u * inv).clamp(0.0, 1.0),
            (v * inv).clamp(0.0, 1.0),
            (w * inv).clamp(0.0, 1.0),
        ];
        if !(bary[0].is_finite() && bary[1].is_finite() && bary[2].is_finite()) {
            return None;
        }
        // Rounding in the shear can leave a tiny non-zero determinant for a triangle whose
        // vertices are collinear or repeated; such a triangle has no normal and is never hit.
        if normal == Vec3::ZERO {
            return None;
        }
        // The side is read off the geometric normal, whatever the axis permutation of the shear.
        let facing = if normal.dot(self.dir) < 0.0 {
            Facing::Front
        } else {
            Facing::Back
        };
        if self.cull_back && facing == Facing::Back {
            return None;
        }
        Some(Hit {
            t,
            b: bary,
            facing,
            index,
        })
    }

    /// Whether the ray's line may pass within `margin` (in every coordinate) of `tri`: `false`
    /// only when no point of the line is that close. The shear maps the line to its axis and a
    /// cube of half-width `margin` around a point of the triangle into a square of half-width
    /// `2 margin` around its image (the shear factors are at most 1), so each edge function of
    /// the projected triangle may fall short of its sign by `2 margin` times the edge's extent;
    /// `f32` rounding of the coordinates and products is allowed for on top.
    #[inline]
    pub fn passes_near(&self, tri: &Triangle, margin: f32) -> bool {
        let a = self.axes.permute(tri.v[0] - self.origin);
        let b = self.axes.permute(tri.v[1] - self.origin);
        let c = self.axes.permute(tri.v[2] - self.origin);
        let (ax, ay) = (a.x - self.sx * a.z, a.y - self.sy * a.z);
        let (bx, by) = (b.x - self.sx * b.z, b.y - self.sy * b.z);
        let (cx, cy) = (c.x - self.sx * c.z, c.y - self.sy * c.z);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        // Coordinates, with the rounding of the differences and the shear (a few units in the
        // last place of each).
        let size = a.abs().max(b.abs()).max(c.abs()).element_sum();
        let reach = 2.0 * margin + 8.0 * f32::EPSILON * size;
        let slack = 16.0 * f32::EPSILON * size * size;
        let edge = |px: f32, py: f32, qx: f32, qy: f32| {
            1.5 * reach * ((px - qx).abs() + (py - qy).abs()) + slack
        };
        let (mu, mv, mw) = (
            edge(bx, by, cx, cy),
            edge(cx, cy, ax, ay),
            edge(ax, ay, bx, by),
        );
        // Written so that NaN passes.
        let below = u < -mu || v < -mv || w < -mw;
        let above = u > mu || v > mv || w > mw;
        !(below && above)
    }

    /// The ray's interval end, for shrinking by a closer hit.
    pub fn tmax(&self) -> f32 {
        self.tmax
    }

    /// The ray's interval start.
    pub fn tmin(&self) -> f32 {
        self.tmin
    }

    /// The ray's origin.
    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// The ray's direction.
    pub fn dir(&self) -> Vec3 {
        self.dir
    }

    /// The ray's time.
    pub fn time(&self) -> f32 {
        self.time
    }

    /// `ray` prepared so that only hits that can beat `best` (under [`Hit::is_closer_than`])
    /// fall in its interval: it ends just after `best.t`, so an equal `t` with a lower index
    /// still gets through.
    pub fn beyond(ray: &Ray, best: Option<Hit>) -> Self {
        let sheared = Self::new(ray);
        match best {
            Some(b) => sheared.with_tmax(libm::nextafterf(b.t, f32::INFINITY).min(sheared.tmax)),
            None => sheared,
        }
    }

    /// The same prepared ray with a new interval end.
    pub fn with_tmax(self, tmax: f32) -> Self {
        Self { tmax, ..self }
    }
}

/// The intersection of `ray` with `tri`, tagged with `index`. Prefer [`ShearedRay`] when one ray
/// meets many triangles.
pub fn intersect(ray: &Ray, tri: &Triangle, index: u32) -> Option<Hit> {
    ShearedRay::new(ray).intersect(tri, index)
}

/// The geometric unit normal, or `None` for a degenerate triangle.
pub fn unit_normal(tri: &Triangle) -> Option<Vec3> {
    tri.normal().try_normalize()
}
