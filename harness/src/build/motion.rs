//! The moving triangles of a scene, owned in the slices the kernel's motion blur borrows.
//!
//! An object moved by whole transforms stores no keys: its MB triangles are *posed*, each its
//! rest triangle under the object's key transforms ([`fuji_kernel::motion::posed_key`]), which
//! is how its keys were placed in the first place (checked bit for bit before it is stored so).
//! Its spans wait for [`MotionParts::settle`]: a triangle whose object is walked in its rest
//! pose needs none, the others get theirs then.

use super::parts::{self, Part, parts_of};
use super::welded;
use crate::error::{Error, Result};
use crate::memory;
use fuji_kernel::Vec3;
use fuji_kernel::motion::frame::Unframed;
use fuji_kernel::motion::{
    AffineKey, Frame, INDEXED, Members, Motion, MotionTriangle, STORED, Slices, Span, Sphere,
    bound_motion, posed_key, spans_for,
};
use fuji_kernel::scene::Shading;
use fuji_kernel::transform::Transform;
use fuji_kernel::triangle::Triangle;

/// The moving triangles of a scene, in the slices the kernel's [`Motion`] borrows.
#[derive(Clone, Debug, Default)]
pub struct MotionParts {
    /// One per MB triangle.
    pub triangles: Vec<MotionTriangle>,
    /// The stored key triangles, each MB triangle's consecutive.
    pub keys: Vec<Triangle>,
    /// Vertex normals per key of the smooth MB triangles.
    pub normals: Vec<[Vec3; 3]>,
    /// Span bounds, each MB triangle's consecutive.
    pub spans: Vec<Span>,
    /// The key transforms of the objects moved by whole transforms, each object's consecutive.
    pub poses: Vec<Transform>,
    /// The moving objects keyed by whole transforms, which may be walked in their rest pose.
    pub posed: Vec<PosedObject>,
    /// Their affine keys, each object's consecutive.
    pub affine: Vec<AffineKey>,
    /// Their rest poses, each object's triangles consecutive, in the order of its MB triangles.
    pub rest: Vec<Triangle>,
    /// The deforming objects (keys stored, none of them whole transforms): their first MB
    /// triangle and count.
    pub deforming: Vec<(u32, u32)>,
    /// The MB triangles of the parts of deforming objects walked in a rest pose, each part's
    /// consecutive ([`Frame::listed`]).
    pub members: Vec<u32>,
    /// The objects and parts walked in their rest pose ([`settle`](Self::settle)), in the order
    /// of their first MB triangles.
    pub frames: Vec<Frame>,
    /// The keys of the posed MB triangles, all told (none of them stored).
    pub posed_keys: usize,
    /// The corners of the indexed MB triangles ([`INDEXED`]): where each vertex's keys start
    /// in `vertices`.
    pub corners: Vec<[u32; 3]>,
    /// The vertex keys of indexed MB triangles, each vertex's consecutive.
    pub vertices: Vec<Vec3>,
    /// Their key normals, at the same indices.
    pub vertex_normals: Vec<Vec3>,
    /// The keys of the indexed MB triangles, all told.
    pub indexed_keys: usize,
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

fn too_many<E>(_: E) -> Error {
    Error::Render("too many moving triangles".to_string())
}

fn short<E>(_: E) -> Error {
    Error::Render("cannot allocate the moving triangles".to_string())
}

/// Whether `a` and `b` are the same bits.
fn same_bits(a: &Triangle, b: &Triangle) -> bool {
    a.v.iter()
        .zip(&b.v)
        .all(|(p, q)| p.to_array().map(f32::to_bits) == q.to_array().map(f32::to_bits))
}

impl MotionParts {
    /// The key triangles of every MB triangle, stored or posed.
    pub fn key_triangles(&self) -> usize {
        self.keys
            .len()
            .saturating_add(self.posed_keys)
            .saturating_add(self.indexed_keys)
    }

    /// The keys of MB triangle `i`, stored or posed (none past the end).
    pub fn keys_of(&self, i: usize) -> impl Iterator<Item = Triangle> + '_ {
        let m = self.triangles.get(i);
        let n = m.map_or(0, |m| m.keys as usize);
        let first = m.map_or(0, |m| m.first_key as usize);
        let stored = m
            .filter(|m| m.rest == STORED)
            .and_then(|_| self.keys.get(first..first.checked_add(n)?))
            .unwrap_or(&[]);
        let corners = m
            .filter(|m| m.rest == INDEXED)
            .and_then(|_| self.corners.get(first))
            .copied();
        let vertex = move |c: u32, k: usize| self.vertices.get(c as usize + k).copied();
        let indexed = corners.into_iter().flat_map(move |c| {
            (0..n).map_while(move |k| {
                Some(Triangle::new(
                    vertex(c[0], k)?,
                    vertex(c[1], k)?,
                    vertex(c[2], k)?,
                ))
            })
        });
        let rest = m
            .filter(|m| m.rest != STORED && m.rest != INDEXED)
            .and_then(|m| self.rest.get(m.rest as usize));
        let poses = self
            .poses
            .get(first..first.saturating_add(n).min(self.poses.len()))
            .unwrap_or(&[]);
        let posed = rest
            .into_iter()
            .flat_map(move |r| poses.iter().map(move |p| posed_key(p, r)));
        stored.iter().copied().chain(posed).chain(indexed)
    }

    /// The most bytes one MB triangle of `keys` keys and `spans` spans per segment takes.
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
            .saturating_add(memory::bytes_of::<Transform>(self.poses.capacity()))
            .saturating_add(memory::bytes_of::<PosedObject>(self.posed.capacity()))
            .saturating_add(memory::bytes_of::<AffineKey>(self.affine.capacity()))
            .saturating_add(memory::bytes_of::<Triangle>(self.rest.capacity()))
            .saturating_add(memory::bytes_of::<Frame>(self.frames.capacity()))
            .saturating_add(memory::bytes_of::<(u32, u32)>(self.deforming.capacity()))
            .saturating_add(memory::bytes_of::<u32>(self.members.capacity()))
            .saturating_add(memory::bytes_of::<[u32; 3]>(self.corners.capacity()))
            .saturating_add(memory::bytes_of::<Vec3>(self.vertices.capacity()))
            .saturating_add(memory::bytes_of::<Vec3>(self.vertex_normals.capacity()))
    }

    /// Appends one MB triangle of `keys` (at least two), with vertex normals per key (kept for a
    /// smooth one), bounding its motion with `per` spans per segment (from [`spans_for`], which
    /// the caller asks first to count the bytes).
    pub fn push(
        &mut self,
        keys: &[Triangle],
        normals: &[[Vec3; 3]],
        per: u32,
        material: u32,
        smooth: bool,
    ) -> Result<()> {
        let first_key = u32::try_from(self.keys.len()).map_err(too_many)?;
        if normals.len() != keys.len() {
            return Err(Error::Render(format!(
                "a moving triangle needs a normal per key, has {} for {}",
                normals.len(),
                keys.len()
            )));
        }
        let first_normal = u32::try_from(self.normals.len()).map_err(too_many)?;
        self.push_bounded(
            keys,
            per,
            (first_key, STORED, first_normal),
            material,
            smooth,
        )?;
        self.push_normals(normals, smooth)?;
        self.keys.extend_from_slice(keys);
        Ok(())
    }

    /// Appends one MB triangle whose keys (`keys`, at least two) are at its `corners` of
    /// [`Self::vertices`], bounding its motion with `per` spans per segment.
    fn push_indexed(
        &mut self,
        keys: &[Triangle],
        corners: [u32; 3],
        per: u32,
        material: u32,
        smooth: bool,
    ) -> Result<()> {
        let first_key = u32::try_from(self.corners.len()).map_err(too_many)?;
        self.push_bounded(keys, per, (first_key, INDEXED, 0), material, smooth)?;
        self.corners.push(corners);
        self.indexed_keys = self.indexed_keys.saturating_add(keys.len());
        Ok(())
    }

    /// Appends the MB triangle of `keys` (at least two) with the given first key, rest and first
    /// normal, `per` spans per segment and the sphere that holds it at every time.
    fn push_bounded(
        &mut self,
        keys: &[Triangle],
        per: u32,
        (first_key, rest, first_normal): (u32, u32, u32),
        material: u32,
        smooth: bool,
    ) -> Result<()> {
        let n = keys.len();
        if n < 2 {
            return Err(Error::Render(format!(
                "a moving triangle needs 2 or more keys, has {n}"
            )));
        }
        let first_span = u32::try_from(self.spans.len()).map_err(too_many)?;
        self.spans
            .resize(self.spans.len() + (n - 1) * per as usize, Span::ZERO);
        let bound = bound_motion(keys, per, &mut self.spans[first_span as usize..])
            .ok_or_else(|| Error::Render("cannot bound a moving triangle".to_string()))?;
        self.triangles.push(MotionTriangle {
            first_key,
            keys: n as u32,
            rest,
            first_normal,
            first_span,
            spans: per,
            bound,
            material,
            smooth,
        });
        Ok(())
    }

    /// The index of `normals`, appended when `smooth`.
    fn push_normals(&mut self, normals: &[[Vec3; 3]], smooth: bool) -> Result<u32> {
        let first = u32::try_from(self.normals.len()).map_err(too_many)?;
        if smooth {
            self.normals.extend_from_slice(normals);
        }
        Ok(first)
    }

    /// Appends the MB triangles of one moving object: `keys[k]` holds its triangles and their
    /// shading at key `k`, `spans[j]` triangle `j`'s spans per segment ([`spans_for`]). An
    /// object moved by whole transforms also gives its triangles `rest` under the key transforms
    /// `poses` (with their `affine` maps): if they make its keys bit for bit, its MB triangles
    /// are posed, else its keys are stored: per vertex when `weld` and its corners share enough
    /// vertices to take fewer bytes so ([`fuji_kernel::motion::INDEXED`]), else per triangle.
    pub fn push_object(
        &mut self,
        keys: &[(&[Triangle], &[Shading])],
        spans: &[u32],
        posed: Option<(&[Transform], &[AffineKey], &[Triangle])>,
        weld: bool,
    ) -> Result<()> {
        let Some(&(first_keys, shading)) = keys.first() else {
            return Ok(());
        };
        let count = first_keys.len();
        let n = keys.len();
        if n < 2
            || keys
                .iter()
                .any(|(t, s)| t.len() != count || s.len() != count)
        {
            return Err(Error::Render(format!(
                "a moving triangle needs 2 or more keys, has {n}"
            )));
        }
        let exact = posed.is_some_and(|(poses, _, rest)| {
            rest.len() == count
                && poses.len() == n
                && poses.iter().zip(keys).all(|(pose, (key, _))| {
                    rest.iter()
                        .zip(*key)
                        .all(|(r, k)| same_bits(&posed_key(pose, r), k))
                })
        });
        let stored_spans: usize = if exact {
            0
        } else {
            spans.iter().map(|&per| per as usize * (n - 1)).sum()
        };
        let smooth = shading.iter().filter(|s| s.smooth).count();
        let stored_bytes = memory::bytes_of::<Triangle>(count.saturating_mul(n))
            .saturating_add(memory::bytes_of::<[Vec3; 3]>(smooth.saturating_mul(n)));
        let welded = (weld && !exact)
            .then(|| welded::weld(keys))
            .flatten()
            .filter(|w| w.bytes() < stored_bytes);
        let base = u32::try_from(self.vertices.len()).map_err(too_many)?;
        let stored = if exact || welded.is_some() { 0 } else { count };
        self.triangles.try_reserve_exact(count).map_err(short)?;
        self.keys
            .try_reserve_exact(stored.saturating_mul(n))
            .map_err(short)?;
        self.normals
            .try_reserve_exact(if welded.is_some() { 0 } else { smooth * n })
            .map_err(short)?;
        self.spans.try_reserve_exact(stored_spans).map_err(short)?;
        if let Some(w) = &welded {
            if u32::try_from(self.vertices.len().saturating_add(w.vertices.len())).is_err() {
                return Err(too_many(()));
            }
            self.corners.try_reserve_exact(count).map_err(short)?;
            self.vertices
                .try_reserve_exact(w.vertices.len())
                .map_err(short)?;
            // Normals are read at their vertex's index: those of earlier flat objects are
            // filled in before a smooth object's.
            if !w.normals.is_empty() {
                let pad = self
                    .vertices
                    .len()
                    .saturating_sub(self.vertex_normals.len());
                self.vertex_normals
                    .try_reserve_exact(pad.saturating_add(w.normals.len()))
                    .map_err(short)?;
                self.vertex_normals.resize(self.vertices.len(), Vec3::ZERO);
            }
            self.vertices.extend_from_slice(&w.vertices);
            self.vertex_normals.extend_from_slice(&w.normals);
        }
        let first = self.triangles.len();
        let first_pose = u32::try_from(self.poses.len()).map_err(too_many)?;
        let first_rest = u32::try_from(self.rest.len()).map_err(too_many)?;
        let mut tri_keys = Vec::with_capacity(n);
        let mut tri_normals = Vec::with_capacity(n);
        let mut scratch = Vec::new();
        for (j, sh) in shading.iter().enumerate() {
            tri_keys.clear();
            tri_keys.extend(keys.iter().map(|(t, _)| t[j]));
            tri_normals.clear();
            tri_normals.extend(keys.iter().map(|(_, s)| s[j].normals));
            let per = spans.get(j).copied().unwrap_or(1);
            if let Some(w) = &welded {
                let corners = w.corners.get(j).ok_or_else(|| too_many(()))?;
                let corners = corners.map(|c| c.saturating_add(base));
                self.push_indexed(&tri_keys, corners, per, sh.material, sh.smooth)?;
                continue;
            }
            if !exact {
                self.push(&tri_keys, &tri_normals, per, sh.material, sh.smooth)?;
                continue;
            }
            // Spans wait for `settle`; the whole sphere is measured now.
            scratch.clear();
            scratch.resize((n - 1) * per as usize, Span::ZERO);
            let bound: Sphere = bound_motion(&tri_keys, per, &mut scratch)
                .ok_or_else(|| Error::Render("cannot bound a moving triangle".to_string()))?;
            let first_normal = self.push_normals(&tri_normals, sh.smooth)?;
            let rest = u32::try_from(j)
                .ok()
                .and_then(|j| first_rest.checked_add(j))
                .ok_or_else(|| too_many(()))?;
            self.posed_keys = self.posed_keys.saturating_add(n);
            self.triangles.push(MotionTriangle {
                first_key: first_pose,
                keys: n as u32,
                rest,
                first_normal,
                first_span: 0,
                spans: 0,
                bound,
                material: sh.material,
                smooth: sh.smooth,
            });
        }
        if posed.is_none() {
            let object = (
                u32::try_from(first).map_err(too_many)?,
                u32::try_from(count).map_err(too_many)?,
            );
            self.deforming.try_reserve(1).map_err(short)?;
            self.deforming.push(object);
        }
        if let Some((poses, affine, rest)) = posed {
            if exact {
                self.poses.try_reserve_exact(poses.len()).map_err(short)?;
                self.poses.extend_from_slice(poses);
            }
            self.push_posed(first, affine, rest)?;
        }
        Ok(())
    }

    /// Records that the MB triangles from `first` on are `rest` under `keys`.
    fn push_posed(&mut self, first: usize, keys: &[AffineKey], rest: &[Triangle]) -> Result<()> {
        let object = PosedObject {
            first: u32::try_from(first).map_err(too_many)?,
            count: u32::try_from(rest.len()).map_err(too_many)?,
            first_key: u32::try_from(self.affine.len()).map_err(too_many)?,
            keys: u32::try_from(keys.len()).map_err(too_many)?,
            first_rest: u32::try_from(self.rest.len()).map_err(too_many)?,
        };
        self.rest.try_reserve_exact(rest.len()).map_err(short)?;
        self.affine.try_reserve_exact(keys.len()).map_err(short)?;
        self.posed.try_reserve(1).map_err(short)?;
        self.rest.extend_from_slice(rest);
        self.affine.extend_from_slice(keys);
        self.posed.push(object);
        Ok(())
    }

    /// Measures the frames of the posed objects and the parts of the deforming ones (when
    /// `rest_poses`, for rays from within `reach`), drops the spans of the MB triangles inside
    /// them, and gives every MB triangle outside them the spans it waited for.
    pub fn settle(&mut self, rest_poses: bool, reach: f32, budget: memory::Budget) -> Result<()> {
        self.forget_parts();
        self.frames = if rest_poses {
            let motion = self.motion()?;
            let mut frames = self.measure(&motion, reach);
            let parts = self.parts(&motion, reach, budget);
            self.append_parts(parts, &mut frames)?;
            frames.sort_by_key(|f| f.first);
            frames
        } else {
            Vec::new()
        };
        let framed: Vec<bool> = {
            let motion = self.motion()?;
            let members = self.listed()?;
            let listed = Unframed {
                inner: &motion,
                hidden: &self.frames,
                listed: &members,
            };
            (0u32..self.triangles.len() as u32)
                .map(|i| listed.framed(i))
                .collect()
        };
        self.drop_spans(&framed)?;
        let waiting: Vec<u32> = (0u32..)
            .zip(self.triangles.iter().zip(&framed))
            .filter(|(_, (m, f))| m.spans == 0 && !**f)
            .map(|(i, _)| i)
            .collect();
        let mut keys = Vec::new();
        for i in waiting {
            let m = self.triangles[i as usize];
            let n = m.keys as usize;
            keys.clear();
            keys.extend(self.keys_of(i as usize));
            if keys.len() != n {
                return Err(Error::Render(
                    "a posed moving triangle has no keys".to_string(),
                ));
            }
            let per = spans_for(&keys);
            let first_span = u32::try_from(self.spans.len()).map_err(too_many)?;
            let count = (n - 1) * per as usize;
            self.spans.try_reserve(count).map_err(short)?;
            self.spans.resize(self.spans.len() + count, Span::ZERO);
            let bound = bound_motion(&keys, per, &mut self.spans[first_span as usize..])
                .ok_or_else(|| Error::Render("cannot bound a moving triangle".to_string()))?;
            let m = &mut self.triangles[i as usize];
            m.first_span = first_span;
            m.spans = per;
            m.bound = bound;
        }
        Ok(())
    }

    /// Drops the spans of the MB triangles that are `framed` (walked in a rest pose, whose test
    /// skips the spheres; a ray tested one triangle after another culls by the whole sphere),
    /// keeping the others' in their order.
    fn drop_spans(&mut self, framed: &[bool]) -> Result<()> {
        let keep = |m: &MotionTriangle| (m.keys as usize).saturating_sub(1) * m.spans as usize;
        if !self
            .triangles
            .iter()
            .zip(framed)
            .any(|(m, &f)| f && m.spans > 0)
        {
            return Ok(());
        }
        let kept: usize = self
            .triangles
            .iter()
            .zip(framed)
            .filter(|&(_, &f)| !f)
            .map(|(m, _)| keep(m))
            .sum();
        let mut spans = Vec::new();
        spans.try_reserve_exact(kept).map_err(short)?;
        for (m, &f) in self.triangles.iter_mut().zip(framed) {
            let count = keep(m);
            if f {
                m.spans = 0;
                m.first_span = 0;
                continue;
            }
            let from = m.first_span as usize;
            let own = self
                .spans
                .get(from..from.saturating_add(count))
                .ok_or_else(|| Error::Render("a moving triangle's spans are missing".into()))?;
            m.first_span = u32::try_from(spans.len()).map_err(too_many)?;
            spans.extend_from_slice(own);
        }
        self.spans = spans;
        Ok(())
    }

    /// The frames of the posed objects that can be walked in their rest pose
    /// ([`Frame::measure`], for rays from within `reach` in every coordinate), in the order of
    /// their first MB triangles.
    fn measure(&self, motion: &Motion, reach: f32) -> Vec<Frame> {
        self.posed
            .iter()
            .filter_map(|o| {
                let rest = self.rest_of(o)?;
                let keys = self
                    .affine
                    .get(o.first_key as usize..)?
                    .get(..o.keys as usize)?;
                Frame::measure(
                    motion,
                    Members::Run(o.first),
                    rest,
                    keys,
                    o.first_key,
                    o.first_rest,
                    reach,
                )
            })
            .collect()
    }

    /// The parts of the deforming objects that can be walked in a rest pose
    /// ([`parts::parts_of`]). An object whose fitting would not fit in `budget` gets none: its
    /// triangles stay in the world-space grids, which give the same image.
    fn parts(&self, motion: &Motion, reach: f32, budget: memory::Budget) -> Vec<Part> {
        self.deforming
            .iter()
            .flat_map(|&(first, count)| {
                let keys = self
                    .triangles
                    .get(first as usize)
                    .map_or(0, |m| m.keys as usize);
                let fitting = "fitting the parts of a deforming object";
                if budget
                    .check(fitting, parts::fitting_bytes(count, keys))
                    .is_err()
                {
                    return Vec::new();
                }
                let key = |i: u32, k: usize| self.keys_of(i as usize).nth(k);
                parts_of(motion, key, (first, count), keys, reach)
            })
            .collect()
    }

    /// Drops the parts a previous [`settle`](Self::settle) appended.
    fn forget_parts(&mut self) {
        let (rest, affine) = self.posed.last().map_or((0, 0), |o| {
            (
                o.first_rest.saturating_add(o.count) as usize,
                o.first_key.saturating_add(o.keys) as usize,
            )
        });
        self.rest.truncate(rest);
        self.affine.truncate(affine);
        self.members.clear();
    }

    /// Appends `parts`' rest triangles, keys and members, and their frames to `frames`.
    fn append_parts(&mut self, parts: Vec<Part>, frames: &mut Vec<Frame>) -> Result<()> {
        let members: usize = parts.iter().map(|p| p.members.len()).sum();
        let keys: usize = parts.iter().map(|p| p.keys.len()).sum();
        self.rest.try_reserve_exact(members).map_err(short)?;
        self.members.try_reserve_exact(members).map_err(short)?;
        self.affine.try_reserve_exact(keys).map_err(short)?;
        frames.try_reserve(parts.len()).map_err(short)?;
        for p in parts {
            let frame = Frame {
                listed: Some(u32::try_from(self.members.len()).map_err(too_many)?),
                first_key: u32::try_from(self.affine.len()).map_err(too_many)?,
                first_rest: u32::try_from(self.rest.len()).map_err(too_many)?,
                ..p.frame
            };
            self.members.extend_from_slice(&p.members);
            self.rest.extend_from_slice(&p.rest);
            self.affine.extend_from_slice(&p.keys);
            frames.push(frame);
        }
        Ok(())
    }

    /// The MB triangles of the parts walked in a rest pose, ascending (what [`Unframed`] reads).
    pub fn listed(&self) -> Result<Vec<u32>> {
        let mut listed = Vec::new();
        listed
            .try_reserve_exact(self.members.len())
            .map_err(short)?;
        listed.extend_from_slice(&self.members);
        listed.sort_unstable();
        Ok(listed)
    }

    fn rest_of(&self, o: &PosedObject) -> Option<&[Triangle]> {
        self.rest
            .get(o.first_rest as usize..)?
            .get(..o.count as usize)
    }

    /// The frames with their rest triangles.
    pub fn framed(&self) -> Vec<(Frame, &[Triangle])> {
        self.frames
            .iter()
            .filter_map(|f| {
                let r = f.first_rest as usize;
                Some((*f, self.rest.get(r..r.checked_add(f.count as usize)?)?))
            })
            .collect()
    }

    /// The slices the kernel's view reads.
    pub fn slices(&self) -> Slices<'_> {
        Slices {
            triangles: &self.triangles,
            keys: &self.keys,
            normals: &self.normals,
            spans: &self.spans,
            poses: &self.poses,
            rest: &self.rest,
            corners: &self.corners,
            vertices: &self.vertices,
            vertex_normals: &self.vertex_normals,
        }
    }

    /// The kernel's view.
    pub fn motion(&self) -> Result<Motion<'_>> {
        Motion::from_slices(self.slices()).map_err(|e| Error::Render(format!("{e}")))
    }
}
