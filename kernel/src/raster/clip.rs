//! Clipping a triangle to what the rasterizer can take: in front of the camera's near plane, and
//! inside a guard band around the image (so fixed-point coordinates stay small).
//!
//! Sutherland–Hodgman clipping on fixed-capacity polygons. A new vertex on an edge is computed from
//! the edge's inside vertex towards its outside vertex, so the two triangles sharing an edge make
//! the very same vertex and stay watertight.

/// The most vertices a clipped polygon can have (3 plus one per clipping plane).
pub const MAX_VERTICES: usize = 8;

/// A polygon vertex in raster space: `x`, `y` (pixels) and `1 / z` (view depth), or in view space
/// before projection.
pub type Vertex = [f64; 3];

/// A convex polygon of at most [`MAX_VERTICES`] vertices.
#[derive(Clone, Copy, Debug)]
pub struct Polygon {
    /// The vertices, the first `len` in use.
    pub v: [Vertex; MAX_VERTICES],
    /// How many are in use.
    pub len: usize,
}

impl Polygon {
    /// The triangle `a, b, c`.
    pub fn triangle(a: Vertex, b: Vertex, c: Vertex) -> Self {
        let mut v = [[0.0; 3]; MAX_VERTICES];
        v[0] = a;
        v[1] = b;
        v[2] = c;
        Self { v, len: 3 }
    }

    /// The part where `inside(vertex) >= 0`, `inside` being affine along edges: new vertices
    /// interpolate every coordinate.
    pub fn clip(&self, inside: impl Fn(&Vertex) -> f64) -> Self {
        let mut out = Self {
            v: [[0.0; 3]; MAX_VERTICES],
            len: 0,
        };
        let mut push = |p: Vertex| {
            if out.len < MAX_VERTICES {
                out.v[out.len] = p;
                out.len += 1;
            }
        };
        for k in 0..self.len {
            let a = self.v[k];
            let b = self.v[(k + 1) % self.len];
            let (da, db) = (inside(&a), inside(&b));
            if da >= 0.0 {
                push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                // From the inside vertex towards the outside one, whichever way the edge runs.
                let (i, o, di, dout) = if da >= 0.0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let t = di / (di - dout);
                push([0, 1, 2].map(|c| i[c] + (o[c] - i[c]) * t));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside() {
        let t = Polygon::triangle([0.0, 0.0, 1.0], [4.0, 0.0, 1.0], [0.0, 4.0, 1.0]);
        let all = t.clip(|v| 10.0 - v[0]);
        assert_eq!(all.len, 3);
        let none = t.clip(|v| v[0] - 10.0);
        assert_eq!(none.len, 0);
        // Cut off the corner at x = 4: a quadrilateral.
        let q = t.clip(|v| 2.0 - v[0]);
        assert_eq!(q.len, 4);
        assert!(q.v[..4].iter().all(|v| v[0] <= 2.0));
        // The same edge clipped from either side gives the same vertex.
        let a = Polygon::triangle([0.0, 0.0, 1.0], [4.0, 1.0, 1.0], [0.0, 4.0, 1.0])
            .clip(|v| 2.0 - v[0]);
        let b = Polygon::triangle([4.0, 1.0, 1.0], [0.0, 0.0, 1.0], [0.0, -4.0, 1.0])
            .clip(|v| 2.0 - v[0]);
        let has = |p: &Polygon, q: Vertex| p.v[..p.len].contains(&q);
        let cut = [2.0, 0.5, 1.0];
        assert!(has(&a, cut) && has(&b, cut));
    }
}
