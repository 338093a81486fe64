//! The moving triangles of a scene, owned in the slices the kernel's motion blur borrows.

use crate::error::{Error, Result};
use fuji_kernel::Vec3;
use fuji_kernel::motion::{Motion, MotionTriangle, Segment, Span, Sphere, bound_motion, spans_for};
use fuji_kernel::triangle::Triangle;

/// The moving triangles of a scene, in the slices the kernel's [`Motion`] borrows.
#[derive(Clone, Debug, Default)]
pub struct MotionParts {
    /// One per MB triangle.
    pub triangles: Vec<MotionTriangle>,
    /// The key triangles, each MB triangle's consecutive.
    pub keys: Vec<Triangle>,
    /// Vertex normals per key (zero for flat triangles).
    pub normals: Vec<[Vec3; 3]>,
    /// Segments (inner control points), each MB triangle's consecutive.
    pub segments: Vec<Segment>,
    /// Span bounds, each MB triangle's consecutive.
    pub spans: Vec<Span>,
}

impl MotionParts {
    /// Appends one MB triangle of `keys` (at least two), with vertex normals per key, bounding
    /// its motion.
    pub fn push(
        &mut self,
        keys: &[Triangle],
        normals: &[[Vec3; 3]],
        material: u32,
        smooth: bool,
    ) -> Result<()> {
        let too_many = |_| Error::Render("too many moving triangles".to_string());
        let first_key = u32::try_from(self.keys.len()).map_err(too_many)?;
        let first_segment = u32::try_from(self.segments.len()).map_err(too_many)?;
        let first_span = u32::try_from(self.spans.len()).map_err(too_many)?;
        let n = keys.len();
        if n < 2 || normals.len() != n {
            return Err(Error::Render(format!(
                "a moving triangle needs 2 or more keys, has {n}"
            )));
        }
        let per = spans_for(keys);
        self.keys.extend_from_slice(keys);
        self.normals.extend_from_slice(normals);
        self.segments
            .resize(self.segments.len() + n - 1, Segment::ZERO);
        self.spans
            .resize(self.spans.len() + (n - 1) * per as usize, Span::ZERO);
        let bound: Sphere = bound_motion(
            keys,
            per,
            &mut self.segments[first_segment as usize..],
            &mut self.spans[first_span as usize..],
        )
        .ok_or_else(|| Error::Render("cannot bound a moving triangle".to_string()))?;
        self.triangles.push(MotionTriangle {
            first_key,
            keys: n as u32,
            first_segment,
            first_span,
            spans: per,
            bound,
            material,
            smooth,
        });
        Ok(())
    }

    /// The kernel's view.
    pub fn motion(&self) -> Result<Motion<'_>> {
        Motion::new(
            &self.triangles,
            &self.keys,
            &self.normals,
            &self.segments,
            &self.spans,
        )
        .map_err(|e| Error::Render(format!("{e}")))
    }
}
