//! The objects of a scene file turned into triangles: primitives and meshes, posed by their
//! transforms, static or moving (a pose per key), counted against the triangle limit first.

use super::welded;
use super::{DEFAULT_SUBDIVISIONS, MAX_COORDINATE, MAX_TRIANGLES, vec3};
use super::{MotionParts, Source};
use crate::error::{Error, Result};
use crate::format::{self, ObjectDef, Shape, TransformDef};
use crate::memory::{self, Budget};
use crate::mesh::{self, Mesh};
use fuji_kernel::Vec3;
use fuji_kernel::motion::{AffineKey, MAX_KEYS, spans_for};
use fuji_kernel::normals::vertex_normals;
use fuji_kernel::scene::Shading;
use fuji_kernel::shapes;
use fuji_kernel::transform::{self as tf, Transform};
use fuji_kernel::triangle::Triangle;
use std::ops::Range;
use std::path::Path;
use std::rc::Rc;

/// One pose of an object: its transform, mesh file and twist at one key (or for good).
pub(super) struct Pose<'o> {
    transform: &'o TransformDef,
    mesh: Option<&'o toml::Spanned<String>>,
    twist: Option<f32>,
}

#[derive(Default)]
pub(super) struct Geometry {
    pub(super) triangles: Vec<Triangle>,
    pub(super) shading: Vec<Shading>,
    pub(super) motion: MotionParts,
    /// The twist of the pose being added, radians per unit of height.
    twist: Option<f32>,
    /// The scene's index of the first material taken from an MTL library.
    pub(super) mtl_base: u32,
    /// The materials taken from MTL libraries, in the order first used.
    pub(super) mtl_materials: Vec<fuji_kernel::material::Material>,
    /// Each (mesh file, material name) taken, and its index in `mtl_materials`.
    mtl_taken: std::collections::BTreeMap<(std::path::PathBuf, String), u32>,
    /// What the meshes' files held that is not used, one line each, without repeats.
    pub(super) warnings: Vec<String>,
    /// The most bytes the geometry may hold ([`Budget`]).
    pub(super) max_bytes: u64,
    /// The mesh file last read and what it held, kept while one object's keys are built (they
    /// read the same file at every key).
    mesh_cache: Option<(std::path::PathBuf, Rc<Mesh>)>,
    /// Whether to keep the mesh file read in `mesh_cache`.
    keeps_mesh: bool,
}

/// The bytes one static triangle takes (its triangle and its shading).
pub(super) const STATIC_BYTES: u64 = (size_of::<Triangle>() + size_of::<Shading>()) as u64;

/// The bytes that static triangles, their shading and moving triangles hold (capacity, not
/// length: what the allocator gave).
pub(super) fn bytes_held(
    triangles: &Vec<Triangle>,
    shading: &Vec<Shading>,
    motion: &MotionParts,
) -> u64 {
    memory::bytes_of::<Triangle>(triangles.capacity())
        .saturating_add(memory::bytes_of::<Shading>(shading.capacity()))
        .saturating_add(motion.bytes_held())
}

/// The transforms of transform keys, their affine maps and whether they all mirror space (their
/// triangles are then wound the other way round), or `None` if only some do.
fn posed_keys(keys: &[TransformDef]) -> Option<(Vec<Transform>, Vec<AffineKey>, bool)> {
    let transforms: Vec<Transform> = keys
        .iter()
        .map(|tf| Transform::from_srt(vec3(tf.scale.0), vec3(tf.rotate.0), vec3(tf.translate.0)))
        .collect::<std::result::Result<_, _>>()
        .ok()?;
    let flips = transforms.first()?.flips_winding();
    transforms
        .iter()
        .all(|t| t.flips_winding() == flips)
        .then(|| {
            let affine = transforms.iter().map(Transform::affine).collect();
            (transforms, affine, flips)
        })
}

static IDENTITY: TransformDef = TransformDef {
    translate: format::Point([0.0; 3]),
    rotate: format::Point([0.0; 3]),
    scale: format::Scale([1.0; 3]),
};

impl Geometry {
    /// Empty geometry that may hold `max_bytes`.
    pub(super) fn within(max_bytes: u64) -> Self {
        Self {
            max_bytes,
            ..Self::default()
        }
    }

    fn bytes_held(&self) -> u64 {
        bytes_held(&self.triangles, &self.shading, &self.motion)
    }

    fn budget(&self) -> Budget {
        Budget::new(self.max_bytes).with(self.bytes_held())
    }

    /// Makes room for `count` more static triangles, within the triangle and byte limits.
    fn reserve(&mut self, count: usize, src: &Source, span: Range<usize>) -> Result<()> {
        self.count(count, src, span.clone())?;
        self.budget()
            .check(
                "the scene's triangles",
                (count as u64).saturating_mul(STATIC_BYTES),
            )
            .map_err(|m| src.at(span.clone(), m))?;
        let short = |_| src.at(span.clone(), "cannot allocate the scene's triangles");
        self.triangles.try_reserve(count).map_err(short)?;
        self.shading.try_reserve(count).map_err(short)?;
        Ok(())
    }

    /// Refuses `count` more triangles past [`MAX_TRIANGLES`].
    fn count(&self, count: usize, src: &Source, span: Range<usize>) -> Result<()> {
        let total = self
            .triangles
            .len()
            .saturating_add(self.motion.key_triangles())
            .saturating_add(count);
        if total > MAX_TRIANGLES {
            return Err(src.at(
                span,
                format!(
                    "the scene would have {total} triangles, above the limit of {MAX_TRIANGLES}"
                ),
            ));
        }
        Ok(())
    }

    fn push(&mut self, t: &Transform, v: [Vec3; 3], n: Option<[Vec3; 3]>, material: u32) {
        // Built-in shapes are centred on the origin: they twist about the y axis.
        let (v, n) = match self.twist {
            Some(rate) => (
                v.map(|p| tf::twist(p, Vec3::ZERO, rate)),
                n.map(|n| [0, 1, 2].map(|i| tf::twist_normal(n[i], v[i], Vec3::ZERO, rate))),
            ),
            None => (v, n),
        };
        let v = v.map(|p| t.point(p));
        let n = n.map(|n| n.map(|x| t.normal(x)));
        self.push_world(v, n, t.flips_winding(), material);
    }

    /// Pushes a world-space triangle; `flip` restores counter-clockwise winding after a mirroring
    /// transform.
    fn push_world(
        &mut self,
        mut v: [Vec3; 3],
        mut n: Option<[Vec3; 3]>,
        flip: bool,
        material: u32,
    ) {
        if flip {
            v.swap(1, 2);
            if let Some(n) = n.as_mut() {
                n.swap(1, 2);
            }
        }
        self.triangles.push(Triangle { v });
        self.shading.push(match n {
            Some(normals) => Shading {
                normals,
                smooth: true,
                material,
            },
            None => Shading::flat(material),
        });
    }

    pub(super) fn add(&mut self, object: &ObjectDef, material: u32, src: &Source) -> Result<()> {
        let before = (self.triangles.len(), self.motion.triangles.len());
        self.add_unchecked(object, material, src)?;
        let keys = (before.1..self.motion.triangles.len()).flat_map(|i| self.motion.keys_of(i));
        let largest = self.triangles[before.0..]
            .iter()
            .copied()
            .chain(keys)
            .flat_map(|t| t.v)
            .map(|v| v.abs().max_element())
            .fold(0.0f32, f32::max);
        if largest > MAX_COORDINATE {
            return Err(src.at(
                object.shape.span(),
                format!(
                    "this object reaches a coordinate of {largest:e}; fuji traces coordinates up \
                     to {MAX_COORDINATE:e} in magnitude (beyond, products of coordinates overflow \
                     32-bit floats and triangles would vanish): scale the scene down"
                ),
            ));
        }
        Ok(())
    }

    fn add_unchecked(&mut self, object: &ObjectDef, material: u32, src: &Source) -> Result<()> {
        let transform = object.transform.as_ref().map_or(&IDENTITY, |t| t.get_ref());
        let Some(motion) = &object.motion else {
            let pose = Pose {
                transform,
                mesh: object.path.as_ref(),
                twist: None,
            };
            return self.add_pose(object, &pose, material, src);
        };
        let span = motion.span();
        let m = motion.get_ref();
        let lists = [
            m.transforms.is_some(),
            m.meshes.is_some(),
            m.twist.is_some(),
        ];
        if lists.iter().filter(|&&l| l).count() != 1 {
            return Err(src.at(
                span,
                "`motion` takes exactly one of `transforms`, `meshes` and `twist`",
            ));
        }
        let mut poses = Vec::new();
        let list_span;
        if let Some(ts) = &m.transforms {
            if let Some(t) = &object.transform {
                return Err(src.at(
                    t.span(),
                    "an object with `motion.transforms` takes its transform from its keys",
                ));
            }
            list_span = ts.span();
            for t in ts.get_ref() {
                poses.push(Pose {
                    transform: t,
                    mesh: object.path.as_ref(),
                    twist: None,
                });
            }
        } else if let Some(ms) = &m.meshes {
            if object.path.is_some() || *object.shape.get_ref() != Shape::Mesh {
                return Err(src.at(
                    ms.span(),
                    "`motion.meshes` belongs to meshes without `path`: it gives the OBJ at each key",
                ));
            }
            list_span = ms.span();
            for path in ms.get_ref() {
                poses.push(Pose {
                    transform,
                    mesh: Some(path),
                    twist: None,
                });
            }
        } else if let Some(tw) = &m.twist {
            list_span = tw.span();
            for a in tw.get_ref() {
                poses.push(Pose {
                    transform,
                    mesh: object.path.as_ref(),
                    twist: Some(a.0.to_radians()),
                });
            }
        } else {
            return Err(src.at(span, "`motion` needs keys"));
        }
        if poses.len() < 2 || poses.len() > MAX_KEYS as usize {
            return Err(src.at(
                list_span,
                format!(
                    "motion needs from 2 to {MAX_KEYS} keys, found {}",
                    poses.len()
                ),
            ));
        }
        let mut keys = Vec::with_capacity(poses.len());
        let mut held = self.budget();
        let mut cache = None;
        for pose in &poses {
            let mut g = Geometry {
                twist: pose.twist,
                mesh_cache: cache.take(),
                keeps_mesh: true,
                ..Geometry::within(held.limit.saturating_sub(held.used))
            };
            g.add_pose(object, pose, material, src)?;
            cache = g.mesh_cache.take();
            held = held.with(g.bytes_held());
            if keys
                .first()
                .is_some_and(|k: &Geometry| k.triangles.len() != g.triangles.len())
            {
                return Err(src.at(
                    list_span,
                    "every key must have the same triangles (the same faces in every OBJ)",
                ));
            }
            keys.push(g);
        }
        // An object whose keys are all equal does not move: it is stored as a static object.
        let first = &keys[0];
        if keys
            .iter()
            .all(|k| k.triangles == first.triangles && k.shading == first.shading)
        {
            self.reserve(first.triangles.len(), src, list_span)?;
            self.triangles.extend_from_slice(&first.triangles);
            self.shading.extend_from_slice(&first.shading);
            return Ok(());
        }
        self.count(first.triangles.len() * keys.len(), src, list_span.clone())?;
        // Keys that are whole transforms of one pose: that pose, for a grid that moves with it.
        let rest = match &m.transforms {
            Some(ts) => {
                let mut g = Geometry {
                    mesh_cache: cache.take(),
                    keeps_mesh: true,
                    ..Geometry::within(held.limit.saturating_sub(held.used))
                };
                let pose = Pose {
                    transform: &IDENTITY,
                    mesh: object.path.as_ref(),
                    twist: None,
                };
                g.add_pose(object, &pose, material, src)?;
                held = held.with(g.bytes_held());
                posed_keys(ts.get_ref()).map(|(poses, affine, flips)| {
                    let mut rest = g.triangles;
                    if flips {
                        rest.iter_mut().for_each(|t| t.v.swap(1, 2));
                    }
                    (poses, affine, rest)
                })
            }
            None => None,
        };
        let posed = rest
            .as_ref()
            .map(|(poses, affine, rest)| (poses.as_slice(), affine.as_slice(), rest.as_slice()));
        self.add_moving(&keys, posed, held, src, list_span)
    }

    /// Appends one MB triangle per triangle of `keys` (the object's geometry at each key), posed
    /// when `posed` gives them, within `held` (which counts the keys' own geometry), checked
    /// before the moving triangles are allocated.
    fn add_moving(
        &mut self,
        keys: &[Geometry],
        posed: Option<(&[Transform], &[AffineKey], &[Triangle])>,
        held: Budget,
        src: &Source,
        span: Range<usize>,
    ) -> Result<()> {
        // One buffer for a triangle's keys, refilled for each.
        let mut tri_keys: Vec<Triangle> = Vec::with_capacity(keys.len());
        let count = keys[0].triangles.len();
        let at_least = |bytes: u64| {
            held.check_at_least("the moving triangles", bytes)
                .map_err(|m| src.at(span.clone(), m))
        };
        let per_triangle = |per: u32| MotionParts::bytes_for(keys.len(), per);
        at_least((count as u64).saturating_mul(per_triangle(1)))?;
        let mut spans = Vec::new();
        spans
            .try_reserve_exact(count)
            .map_err(|_| src.at(span.clone(), "cannot allocate the moving triangles"))?;
        let mut bytes = 0u64;
        for j in 0..count {
            tri_keys.clear();
            tri_keys.extend(keys.iter().map(|k| k.triangles[j]));
            let per = spans_for(&tri_keys);
            bytes = bytes.saturating_add(per_triangle(per));
            let rest = ((count - j - 1) as u64).saturating_mul(per_triangle(1));
            at_least(bytes.saturating_add(rest))?;
            spans.push(per);
        }
        // Welding is left out, never refused, when its transient bytes do not fit.
        let smooth = keys[0].shading.iter().any(|s| s.smooth);
        let weld = held
            .with(bytes)
            .check(
                "welding the moving triangles' vertices",
                welded::transient_bytes(count).saturating_add(welded::bytes(
                    count,
                    count.saturating_mul(3),
                    keys.len(),
                    smooth,
                )),
            )
            .is_ok();
        let keys: Vec<(&[Triangle], &[Shading])> = keys
            .iter()
            .map(|k| (k.triangles.as_slice(), k.shading.as_slice()))
            .collect();
        self.motion.push_object(&keys, &spans, posed, weld)
    }

    fn add_pose(
        &mut self,
        object: &ObjectDef,
        pose: &Pose,
        material: u32,
        src: &Source,
    ) -> Result<()> {
        let shape = *object.shape.get_ref();
        let shape_span = object.shape.span();
        if let (Some(path), false) = (&object.path, shape == Shape::Mesh) {
            return Err(src.at(path.span(), "`path` belongs to meshes only"));
        }
        if let (Some(sub), false) = (&object.subdivisions, shape == Shape::Icosphere) {
            return Err(src.at(sub.span(), "`subdivisions` belongs to icospheres only"));
        }
        let flat_shape = matches!(shape, Shape::Quad | Shape::Cube);
        if object.smooth == Some(true) && flat_shape {
            return Err(src.at(
                shape_span,
                "quads and cubes are flat: `smooth` cannot be true",
            ));
        }
        let smooth = object.smooth.unwrap_or(!flat_shape);
        let tf = pose.transform;
        let t = Transform::from_srt(vec3(tf.scale.0), vec3(tf.rotate.0), vec3(tf.translate.0))
            .map_err(|e| src.at(shape_span.clone(), format!("bad transform: {e}")))?;
        match shape {
            Shape::Quad => {
                self.reserve(2, src, shape_span)?;
                for tri in shapes::quad() {
                    self.push(&t, tri.v, None, material);
                }
            }
            Shape::Cube => {
                self.reserve(12, src, shape_span)?;
                for tri in shapes::cube() {
                    self.push(&t, tri.v, None, material);
                }
            }
            Shape::Icosphere => {
                let (level, span) = match &object.subdivisions {
                    Some(s) => (s.get_ref().0, s.span()),
                    None => (DEFAULT_SUBDIVISIONS, shape_span),
                };
                let count = shapes::icosphere_len(level)
                    .ok_or_else(|| src.at(span.clone(), "subdivision level too high"))?;
                self.reserve(count, src, span)?;
                for k in 0..count {
                    if let Some(tri) = shapes::icosphere_triangle(level, k) {
                        // On the unit sphere the position is the normal.
                        self.push(&t, tri.v, smooth.then_some(tri.v), material);
                    }
                }
            }
            Shape::Mesh => {
                let Some(rel) = pose.mesh else {
                    return Err(src.at(shape_span, "a mesh needs `path`, the OBJ file"));
                };
                let path = src.dir.join(rel.get_ref());
                let mesh = match &self.mesh_cache {
                    Some((read, mesh)) if *read == path => Rc::clone(mesh),
                    _ => {
                        let mesh = mesh::load(&path).map_err(|message| Error::Mesh {
                            scene: src.path.clone(),
                            mesh: path.clone(),
                            message,
                        })?;
                        let mesh = Rc::new(mesh);
                        if self.keeps_mesh {
                            self.mesh_cache = Some((path.clone(), Rc::clone(&mesh)));
                        }
                        mesh
                    }
                };
                self.reserve(mesh.faces.len(), src, rel.span())?;
                for w in &mesh.warnings {
                    let line = format!("{}: {w}", path.display());
                    if !self.warnings.contains(&line) {
                        self.warnings.push(line);
                    }
                }
                // A material the scene names wins over the file's own.
                let own: Vec<u32> = if object.material.is_some() {
                    Vec::new()
                } else {
                    mesh.materials
                        .iter()
                        .map(|m| self.take_mtl(&path, m))
                        .collect()
                };
                let materials: Vec<u32> = mesh
                    .face_materials
                    .iter()
                    .map(|m| {
                        m.and_then(|i| own.get(i as usize).copied())
                            .unwrap_or(material)
                    })
                    .collect();
                self.add_mesh(&mesh, &t, smooth, &materials, src, &path)?;
            }
        }
        Ok(())
    }

    /// The scene's index of MTL material `m` of the mesh at `path`, taken once.
    fn take_mtl(&mut self, path: &Path, m: &mesh::MtlMaterial) -> u32 {
        let key = (path.to_path_buf(), m.name.clone());
        if let Some(&i) = self.mtl_taken.get(&key) {
            return self.mtl_base + i;
        }
        let i = self.mtl_materials.len() as u32;
        self.mtl_materials.push(m.material);
        self.mtl_taken.insert(key, i);
        self.mtl_base + i
    }

    /// Adds `mesh`'s faces, face `f` of material `materials[f]`.
    fn add_mesh(
        &mut self,
        mesh: &Mesh,
        t: &Transform,
        smooth: bool,
        materials: &[u32],
        src: &Source,
        path: &Path,
    ) -> Result<()> {
        let mesh_error = |message: String| Error::Mesh {
            scene: src.path.clone(),
            mesh: path.to_path_buf(),
            message,
        };
        // A mesh twists about the vertical through the centre of its bounds.
        let (lo, hi) = mesh.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let centre = (lo + hi) * 0.5;
        let twist = |p: Vec3| self.twist.map_or(p, |rate| tf::twist(p, centre, rate));
        let world: Vec<Vec3> = mesh.positions.iter().map(|&p| t.point(twist(p))).collect();
        let normals: Option<Vec<Vec3>> = match (smooth, mesh.normals.is_empty()) {
            (false, _) => None,
            // OBJ normals turn with the twist at their vertex's height (normals are per vertex
            // in tobj's single-index layout).
            (true, false) => Some(
                mesh.normals
                    .iter()
                    .zip(&mesh.positions)
                    .map(|(&n, p)| {
                        t.normal(
                            self.twist
                                .map_or(n, |rate| tf::twist_normal(n, *p, centre, rate)),
                        )
                    })
                    .collect(),
            ),
            (true, true) => {
                let mut faces = mesh.faces.clone();
                if t.flips_winding() {
                    faces.iter_mut().for_each(|f| f.swap(1, 2));
                }
                let mut out = vec![Vec3::ZERO; world.len()];
                vertex_normals(&world, &faces, &mut out).map_err(|e| mesh_error(format!("{e}")))?;
                Some(out)
            }
        };
        for (f, face) in mesh.faces.iter().enumerate() {
            let get = |i: u32| world.get(i as usize).copied();
            let (Some(a), Some(b), Some(c)) = (get(face[0]), get(face[1]), get(face[2])) else {
                return Err(mesh_error(format!("face {} is out of range", f + 1)));
            };
            let n = normals
                .as_ref()
                .map(|ns| face.map(|i| ns.get(i as usize).copied().unwrap_or(Vec3::ZERO)));
            let material = materials.get(f).copied().unwrap_or(0);
            self.push_world([a, b, c], n, t.flips_winding(), material);
        }
        Ok(())
    }
}
