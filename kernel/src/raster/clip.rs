//! Clipping a triangle to what the rasterizer can take: in front of the camera's near plane, and
//! inside a guard band around the image (so fixed-point coordinates stay small).
//!
//! Sutherland–Hodgman clipping on fixed-capacity polygons. A new vertex on an edge is computed from
//! the edge's inside vertex towards its outside vertex, so the two triangles sharing an edge make
//! the very same vertex and stay watertight.

/// The most vertices a clipped polygon can have (3 plus one per clipping plane).
pub const MAX_VERTICES: usize = 8;

use heapless::Vec;

/// A polygon vertex in raster space: `x`, `y` (pixels) and `1 / z` (view depth), or in view space
/// before projection.
pub type Vertex = [f64; 3];

/// A convex polygon of at most [`MAX_VERTICES`] vertices. Its vertices are private, so no
/// polygon claims more vertices than it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    v: Vec<Vertex, MAX_VERTICES>,
}

/// A clip whose result would have more than [`MAX_VERTICES`] vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TooManyVertices;

impl Polygon {
    /// The triangle `a, b, c`.
    pub fn triangle(a: Vertex, b: Vertex, c: Vertex) -> Self {
        let mut v = Vec::new();
        // Three vertices fit the capacity.
        let _ = v.extend_from_slice(&[a, b, c]);
        Self { v }
    }

    /// The polygon of `vertices`, or `None` for more than [`MAX_VERTICES`].
    pub fn from_vertices(vertices: &[Vertex]) -> Option<Self> {
        Vec::from_slice(vertices).ok().map(|v| Self { v })
    }

    /// The vertices, in order.
    pub fn vertices(&self) -> &[Vertex] {
        &self.v
    }

    /// How many vertices there are.
    pub fn len(&self) -> usize {
        self.v.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.v.is_empty()
    }

    /// Each vertex replaced by `f(vertex)`.
    pub fn map(mut self, f: impl Fn(&Vertex) -> Vertex) -> Self {
        for v in self.v.iter_mut() {
            *v = f(v);
        }
        self
    }

    /// The part where `inside(vertex) >= 0`, `inside` being affine along edges: new vertices
    /// interpolate every coordinate. Each plane adds at most one vertex to a convex polygon, so a
    /// triangle takes five clips; a sixth may not fit.
    pub fn clip(&self, inside: impl Fn(&Vertex) -> f64) -> Result<Self, TooManyVertices> {
        let mut out = Vec::new();
        let n = self.v.len();
        for k in 0..n {
            let a = self.v[k];
            let b = self.v[(k + 1) % n];
            let (da, db) = (inside(&a), inside(&b));
            if da >= 0.0 {
                out.push(a).map_err(|_| TooManyVertices)?;
            }
            if (da >= 0.0) != (db >= 0.0) {
                // From the inside vertex towards the outside one, whichever way the edge runs.
                let (i, o, di, dout) = if da >= 0.0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let t = di / (di - dout);
                out.push([0, 1, 2].map(|c| i[c] + (o[c] - i[c]) * t))
                    .map_err(|_| TooManyVertices)?;
            }
        }
        Ok(Self { v: out })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside() {
        let t = Polygon::triangle([0.0, 0.0, 1.0], [4.0, 0.0, 1.0], [0.0, 4.0, 1.0]);
        let all = t.clip(|v| 10.0 - v[0]).unwrap();
        assert_eq!(all.len(), 3);
        let none = t.clip(|v| v[0] - 10.0).unwrap();
        assert!(none.is_empty());
        // Cut off the corner at x = 4: a quadrilateral.
        let q = t.clip(|v| 2.0 - v[0]).unwrap();
        assert_eq!(q.len(), 4);
        assert!(q.vertices().iter().all(|v| v[0] <= 2.0));
        // The same edge clipped from either side gives the same vertex.
        let a = Polygon::triangle([0.0, 0.0, 1.0], [4.0, 1.0, 1.0], [0.0, 4.0, 1.0])
            .clip(|v| 2.0 - v[0])
            .unwrap();
        let b = Polygon::triangle([4.0, 1.0, 1.0], [0.0, 0.0, 1.0], [0.0, -4.0, 1.0])
            .clip(|v| 2.0 - v[0])
            .unwrap();
        let has = |p: &Polygon, q: Vertex| p.vertices().contains(&q);
        let cut = [2.0, 0.5, 1.0];
        assert!(has(&a, cut) && has(&b, cut));
    }

    /// Clipping a polygon already at the capacity against a plane that cuts a corner off is
    /// refused, and no polygon of more vertices than the capacity can be made.
    #[test]
    fn the_capacity_is_explicit() {
        let ring: [Vertex; MAX_VERTICES] = core::array::from_fn(|k| {
            let a = k as f64 * core::f64::consts::TAU / MAX_VERTICES as f64;
            [libm::cos(a), libm::sin(a), 1.0]
        });
        let full = Polygon::from_vertices(&ring).unwrap();
        assert_eq!(full.clip(|v| 0.9 - v[0]), Err(TooManyVertices));
        let nine = [[0.0; 3]; MAX_VERTICES + 1];
        assert_eq!(Polygon::from_vertices(&nine), None);
    }
}
