//! The moving triangles of a scene, owned in the slices the kernel's motion blur borrows.

use crate::error::{Error, Result};
use crate::memory;
use fuji_kernel::Vec3;
use fuji_kernel::motion::{AffineKey, Frame, Motion, MotionTriangle, Span, Sphere, bound_motion};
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
    /// Span bounds, each MB triangle's consecutive.
    pub spans: Vec<Span>,
    /// The moving objects keyed by whole transforms, which may be walked in their rest pose.
    pub posed: Vec<PosedObject>,
    /// Their affine keys, each object's consecutive.
    pub affine: Vec<AffineKey>,
    /// Their rest poses, each object's triangles consecutive, in the order of its MB triangles.
    pub rest: Vec<Triangle>,
}

/// A moving object keyed by whole transforms: its MB triangles `first..first + count` are its
/// rest triangles `first_rest..` under its affine keys `first_key..first_key + keys`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PosedObject {
    /// Its first MB triangle.
    pub first: u32,
    /// Its MB triangles.
    pub count: u32,
    /// Its first affine key.
    pub first_key: u32,
    /// Its keys.
    pub keys: u32,
    /// Its first rest triangle.
    pub first_rest: u32,
}

impl MotionParts {
    /// The bytes one MB triangle of `keys` keys and `spans` spans per segment takes.
    pub fn bytes_for(keys: usize, spans: u32) -> u64 {
        let segments = keys.saturating_sub(1);
        memory::bytes_of::<MotionTriangle>(1)
            .saturating_add(memory::bytes_of::<Triangle>(keys))
            .saturating_add(memory::bytes_of::<[Vec3; 3]>(keys))
            .saturating_add(memory::bytes_of::<Span>(
                segments.saturating_mul(spans as usize),
            ))
    }

    /// The bytes its slices hold.
    pub fn bytes_held(&self) -> u64 {
        memory::bytes_of::<MotionTriangle>(self.triangles.capacity())
            .saturating_add(memory::bytes_of::<Triangle>(self.keys.capacity()))
            .saturating_add(memory::bytes_of::<[Vec3; 3]>(self.normals.capacity()))
            .saturating_add(memory::bytes_of::<Span>(self.spans.capacity()))
            .saturating_add(memory::bytes_of::<PosedObject>(self.posed.capacity()))
            .saturating_add(memory::bytes_of::<AffineKey>(self.affine.capacity()))
            .saturating_add(memory::bytes_of::<Triangle>(self.rest.capacity()))
    }

    /// Records that the MB triangles from `first` on are `rest` under `keys`.
    pub fn push_posed(
        &mut self,
        first: usize,
        keys: &[AffineKey],
        rest: &[Triangle],
    ) -> Result<()> {
        let too_many = |_| Error::Render("too many moving triangles".to_string());
        let object = PosedObject {
            first: u32::try_from(first).map_err(too_many)?,
            count: u32::try_from(rest.len()).map_err(too_many)?,
            first_key: u32::try_from(self.affine.len()).map_err(too_many)?,
            keys: u32::try_from(keys.len()).map_err(too_many)?,
            first_rest: u32::try_from(self.rest.len()).map_err(too_many)?,
        };
        let short = |_| Error::Render("cannot allocate the moving triangles".to_string());
        self.rest.try_reserve_exact(rest.len()).map_err(short)?;
        self.affine.try_reserve_exact(keys.len()).map_err(short)?;
        self.posed.try_reserve(1).map_err(short)?;
        self.rest.extend_from_slice(rest);
        self.affine.extend_from_slice(keys);
        self.posed.push(object);
        Ok(())
    }

    /// The frames of the posed objects that can be walked in their rest pose
    /// ([`Frame::measure`], for rays from within `reach` in every coordinate), each with its
    /// rest triangles.
    pub fn frames(&self, motion: &Motion, reach: f32) -> Vec<(Frame, &[Triangle])> {
        self.posed
            .iter()
            .filter_map(|o| {
                let rest = self
                    .rest
                    .get(o.first_rest as usize..)?
                    .get(..o.count as usize)?;
                let keys = self
                    .affine
                    .get(o.first_key as usize..)?
                    .get(..o.keys as usize)?;
                Frame::measure(
                    motion,
                    o.first,
                    rest,
                    keys,
                    o.first_key,
                    o.first_rest,
                    reach,
                )
                .map(|f| (f, rest))
            })
            .collect()
    }

    /// Makes room for `count` more MB triangles of `keys` keys and `spans` spans in all, or says
    /// why not.
    pub fn reserve(
        &mut self,
        count: usize,
        keys: usize,
        spans: usize,
    ) -> std::result::Result<(), &'static str> {
        let short = |_| "cannot allocate the moving triangles";
        self.triangles.try_reserve_exact(count).map_err(short)?;
        self.keys
            .try_reserve_exact(count.saturating_mul(keys))
            .map_err(short)?;
        self.normals
            .try_reserve_exact(count.saturating_mul(keys))
            .map_err(short)?;
        self.spans.try_reserve_exact(spans).map_err(short)
    }

    /// Appends one MB triangle of `keys` (at least two), with vertex normals per key, bounding
    /// its motion with `per` spans per segment (from [`spans_for`], which the caller asks first to
    /// count the bytes).
    ///
    /// [`spans_for`]: fuji_kernel::motion::spans_for
    pub fn push(
        &mut self,
        keys: &[Triangle],
        normals: &[[Vec3; 3]],
        per: u32,
        material: u32,
        smooth: bool,
    ) -> Result<()> {
        let too_many = |_| Error::Render("too many moving triangles".to_string());
        let first_key = u32::try_from(self.keys.len()).map_err(too_many)?;
        let first_span = u32::try_from(self.spans.len()).map_err(too_many)?;
        let n = keys.len();
        if n < 2 || normals.len() != n {
            return Err(Error::Render(format!(
                "a moving triangle needs 2 or more keys, has {n}"
            )));
        }
        self.keys.extend_from_slice(keys);
        self.normals.extend_from_slice(normals);
        self.spans
            .resize(self.spans.len() + (n - 1) * per as usize, Span::ZERO);
        let bound: Sphere = bound_motion(keys, per, &mut self.spans[first_span as usize..])
            .ok_or_else(|| Error::Render("cannot bound a moving triangle".to_string()))?;
        self.triangles.push(MotionTriangle {
            first_key,
            keys: n as u32,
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
        Motion::new(&self.triangles, &self.keys, &self.normals, &self.spans)
            .map_err(|e| Error::Render(format!("{e}")))
    }
}
