//! From a parsed scene file to the kernel's flat arrays: triangles, shading, materials, lights,
//! camera and settings.
//!
//! Limits are checked here, before anything large is allocated: the image size
//! ([`MAX_PIXELS`]) and the triangle count ([`MAX_TRIANGLES`], counted before a primitive is
//! generated). Geometry is computed by the kernel (shapes, transforms, vertex normals) so that it
//! is bit-identical on every target.

use crate::error::{Error, Location, Result};
use crate::format::{
    self, CausticsDef, DiscSamplingDef, FresnelDef, IntegratorDef, MAX_SIDE, ObjectDef, SceneFile,
    Shape, TransformDef,
};
use crate::mesh::{self, Mesh};
use crate::photons::PhotonSettings;
use fuji_kernel::Vec3;
use fuji_kernel::accel::Accel;
use fuji_kernel::camera::{Camera, CameraError};
use fuji_kernel::grid::GridParams;
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::light::{DiscSampling, Light};
use fuji_kernel::material::{Caustics, Material};
use fuji_kernel::motion::{
    MAX_KEYS, Motion, MotionTriangle, Segment, Span, Sphere, Stages, bound_motion, spans_for,
};
use fuji_kernel::normals::vertex_normals;
use fuji_kernel::scene::{MAX_SPP, Scene, Settings, Shading};
use fuji_kernel::shapes;
use fuji_kernel::transform::{self as tf, Transform};
use fuji_kernel::triangle::Triangle;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The most pixels an image may have (64 Mi, a 768 MiB linear RGB buffer).
pub const MAX_PIXELS: u64 = 1 << 26;
/// The most triangles a scene may have.
pub const MAX_TRIANGLES: usize = 1 << 26;
/// The icosphere subdivision level used when a scene does not give one.
pub const DEFAULT_SUBDIVISIONS: u32 = 2;

/// The text of a scene and where it came from.
#[derive(Clone, Debug)]
pub struct Source {
    /// The file, or `<built-in>`, for messages.
    pub path: PathBuf,
    /// The folder mesh paths are relative to.
    pub dir: PathBuf,
    /// The TOML text.
    pub text: String,
}

impl Source {
    /// Reads the scene file at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Scene {
            location: Location::of_offset(path, "", 0),
            message: format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Ok(Self {
            path: path.to_path_buf(),
            dir,
            text,
        })
    }

    /// Scene text made in code, named `name` for messages; meshes are relative to the working
    /// folder.
    pub fn inline(name: &str, text: impl Into<String>) -> Self {
        Self {
            path: PathBuf::from(name),
            dir: PathBuf::from("."),
            text: text.into(),
        }
    }

    /// Parses and builds this scene with `overrides`.
    pub fn build(&self, overrides: &Overrides) -> Result<Built> {
        build(&self.parse()?, self, overrides)
    }

    /// The built-in default scene.
    pub fn builtin() -> Self {
        Self {
            path: PathBuf::from("<built-in>"),
            dir: PathBuf::from("."),
            text: crate::DEFAULT_SCENE.to_string(),
        }
    }

    /// Parses the text.
    pub fn parse(&self) -> Result<SceneFile> {
        format::parse(&self.text, &self.path)
    }

    fn at(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        Error::Scene {
            location: Location::of_offset(&self.path, &self.text, span.start),
            message: message.into(),
        }
    }

    fn whole(&self, message: impl Into<String>) -> Error {
        Error::SceneWhole {
            path: self.path.clone(),
            message: message.into(),
        }
    }
}

/// Command-line values that replace the scene's own.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `--width`.
    pub width: Option<u32>,
    /// `--height`.
    pub height: Option<u32>,
    /// `--spp`.
    pub spp: Option<u32>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--grid-density`.
    pub grid_density: Option<f32>,
    /// `--motion-stages`.
    pub motion_stages: Option<Stages>,
}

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

/// A scene ready for the kernel: it owns the arrays the kernel's [`Scene`] borrows.
#[derive(Clone, Debug)]
pub struct Built {
    /// Triangles, world space.
    pub triangles: Vec<Triangle>,
    /// One entry per triangle.
    pub shading: Vec<Shading>,
    /// Materials: the scene's, sorted by name, then the default grey.
    pub materials: Vec<Material>,
    /// Lights.
    pub lights: Vec<Light>,
    /// The camera.
    pub camera: Camera,
    /// Render settings.
    pub settings: Settings,
    /// How finely the grid divides space.
    pub grid: GridParams,
    /// Photon maps to build.
    pub photons: PhotonSettings,
    /// Moving triangles; scene triangle `triangles.len() + i` is MB triangle `i`.
    pub motion: MotionParts,
}

impl Built {
    /// The kernel's view of this scene, static triangles traced with `accel`, moving ones by
    /// brute force.
    pub fn scene<'a>(&'a self, accel: Accel<'a>) -> Result<Scene<'a>> {
        self.scene_with(accel, Accel::Brute)
    }

    /// The kernel's view of this scene, static triangles traced with `accel`, moving ones with
    /// `motion_accel` (built over [`Built::motion`]).
    pub fn scene_with<'a>(
        &'a self,
        accel: Accel<'a>,
        motion_accel: Accel<'a>,
    ) -> Result<Scene<'a>> {
        let fail = |e| Error::Render(format!("{e}"));
        Scene::new(
            &self.triangles,
            &self.shading,
            &self.materials,
            &self.lights,
            self.camera,
            self.settings,
            accel,
        )
        .and_then(|s| {
            let m = &self.motion;
            let motion = Motion::new(&m.triangles, &m.keys, &m.normals, &m.segments, &m.spans)
                .map_err(|_| fuji_kernel::scene::SceneError::TooManyMoving)?;
            s.with_motion(motion, motion_accel)
        })
        .map_err(fail)
    }

    /// The same scene frozen at frame time `time`: every MB triangle built at that time and
    /// appended, static, after the static triangles (so it keeps its scene index).
    pub fn posed(&self, time: f32) -> Result<Built> {
        let motion = self.motion.motion()?;
        let mut out = self.clone();
        out.motion = MotionParts::default();
        for (m, i) in motion.triangles().iter().zip(0u32..) {
            let tri = motion
                .triangle_at(i, time)
                .ok_or_else(|| Error::Render(format!("MB triangle {i} has no keys")))?;
            let normals = m.smooth.then(|| motion.normals_at(i, time)).flatten();
            out.triangles.push(tri);
            out.shading.push(Shading {
                normals: normals.unwrap_or([Vec3::ZERO; 3]),
                smooth: normals.is_some(),
                material: m.material,
            });
        }
        Ok(out)
    }
}

fn vec3(p: [f32; 3]) -> Vec3 {
    Vec3::from_array(p)
}

fn check_override(flag: &'static str, v: Option<u32>, max: u32) -> Result<()> {
    match v {
        Some(v) if v == 0 || v > max => Err(Error::Argument {
            flag,
            message: format!("expected an integer from 1 to {max}, found {v}"),
        }),
        _ => Ok(()),
    }
}

/// Builds `file` (parsed from `src`) with `overrides` applied.
pub fn build(file: &SceneFile, src: &Source, overrides: &Overrides) -> Result<Built> {
    check_override("--width", overrides.width, MAX_SIDE)?;
    check_override("--height", overrides.height, MAX_SIDE)?;
    check_override("--spp", overrides.spp, MAX_SPP)?;
    if let Some(d) = overrides.grid_density {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::Argument {
                flag: "--grid-density",
                message: format!("expected a positive number, found {d}"),
            });
        }
    }
    let r = &file.render;
    let width = overrides.width.unwrap_or(r.width.get_ref().0);
    let height = overrides.height.unwrap_or(r.height.get_ref().0);
    let pixels = u64::from(width) * u64::from(height);
    if pixels > MAX_PIXELS {
        let message = format!(
            "an image of {width} x {height} = {pixels} pixels exceeds the limit of {MAX_PIXELS}"
        );
        return Err(match (overrides.width, overrides.height) {
            (None, None) if !r.width.span().is_empty() => src.at(r.width.span(), message),
            (None, None) => src.whole(message),
            _ => Error::Argument {
                flag: "--width/--height",
                message,
            },
        });
    }
    let settings = Settings {
        width,
        height,
        spp: overrides.spp.unwrap_or(r.spp.0),
        seed: overrides.seed.unwrap_or(r.seed.0),
        max_depth: r.max_depth.0,
        background: vec3(r.background.0),
        disc_sampling: match r.disc_sampling {
            DiscSamplingDef::Table => DiscSampling::Table,
            DiscSamplingDef::Random => DiscSampling::Random,
        },
        motion_stages: overrides.motion_stages.unwrap_or(Stages::ALL),
        disc_jitter: 1.0,
        lens_samples: r.lens_samples.0,
        time_samples: r.time_samples.0,
        integrator: match r.integrator {
            IntegratorDef::Whitted => Integrator::Whitted,
            IntegratorDef::Path => Integrator::Path(PathSettings {
                diffuse_bounces: r.diffuse_bounces.0,
                max_bounces: r.path_bounces.0,
            }),
        },
    };

    let c = &file.camera;
    let shutter = [c.shutter.get_ref()[0].0, c.shutter.get_ref()[1].0];
    let camera = Camera::look_at(
        vec3(c.position.0),
        vec3(c.look_at.0),
        vec3(c.up.0),
        c.fov.get_ref().0,
        width,
        height,
        shutter,
    )
    .map_err(|e| match e {
        CameraError::FieldOfView => src.at(
            c.fov.span(),
            format!(
                "field of view must be between 0 and 180 degrees, found {}",
                c.fov.get_ref().0
            ),
        ),
        CameraError::Shutter => src.at(
            c.shutter.span(),
            "the shutter closes before it opens".to_string(),
        ),
        CameraError::NoDirection => src.whole("camera: position and look_at are the same point"),
        CameraError::DegenerateUp => {
            src.whole("camera: up is zero or parallel to the viewing direction")
        }
        other => src.whole(format!("camera: {other:?}")),
    })?;
    let focal = c.focal_distance.as_ref().map_or_else(
        || (vec3(c.look_at.0) - vec3(c.position.0)).length(),
        |f| f.get_ref().0,
    );
    let camera = camera.with_lens(c.lens_radius.0, focal).map_err(|_| {
        src.whole(format!(
            "camera: a lens of radius {} cannot focus at distance {focal}",
            c.lens_radius.0
        ))
    })?;

    let names: Vec<&String> = file.materials.keys().collect();
    let mut materials: Vec<Material> = file
        .materials
        .values()
        .map(|m| Material {
            diffuse: vec3(m.diffuse.0),
            mirror: vec3(m.mirror.0),
            gloss: m.gloss.0.to_radians(),
            transmission: vec3(m.transmission.0),
            ior: m.ior.0,
            schlick: m.fresnel == FresnelDef::Schlick,
            caustics: match m.caustics {
                CausticsDef::None => Caustics::None,
                CausticsDef::One => Caustics::Normal,
                CausticsDef::Two => Caustics::Refracted,
            },
        })
        .collect();
    let default_material = materials.len() as u32;
    materials.push(Material::DEFAULT);

    let mut geometry = Geometry::default();
    for object in &file.objects {
        let material = match &object.material {
            None => default_material,
            Some(name) => match names.iter().position(|n| *n == name.get_ref()) {
                Some(i) => i as u32,
                None => {
                    let known = if names.is_empty() {
                        "none are defined".to_string()
                    } else {
                        names
                            .iter()
                            .map(|n| n.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    return Err(src.at(
                        name.span(),
                        format!("unknown material '{}' (known: {known})", name.get_ref()),
                    ));
                }
            },
        };
        geometry.add(object, material, src)?;
    }

    let lights = file
        .lights
        .iter()
        .map(|l| {
            Light::ball(
                vec3(l.position.0),
                vec3(l.intensity.0),
                l.radius.0,
                l.shadow_rays.0,
            )
        })
        .collect();

    Ok(Built {
        triangles: geometry.triangles,
        shading: geometry.shading,
        materials,
        lights,
        camera,
        settings,
        grid: GridParams::scaled(overrides.grid_density.unwrap_or(file.grid.density.0)),
        motion: geometry.motion,
        photons: PhotonSettings {
            count: file.photons.count.0,
            gather: file.photons.gather.0,
            radius: file.photons.radius.0,
            max_bounces: file.photons.max_bounces.0,
            global: true,
        },
    })
}

/// One pose of an object: its transform, mesh file and twist at one key (or for good).
struct Pose<'o> {
    transform: &'o TransformDef,
    mesh: Option<&'o toml::Spanned<String>>,
    twist: Option<f32>,
}

#[derive(Default)]
struct Geometry {
    triangles: Vec<Triangle>,
    shading: Vec<Shading>,
    motion: MotionParts,
    /// The twist of the pose being added, radians per unit of height.
    twist: Option<f32>,
}

static IDENTITY: TransformDef = TransformDef {
    translate: format::Point([0.0; 3]),
    rotate: format::Point([0.0; 3]),
    scale: format::Scale([1.0; 3]),
};

impl Geometry {
    fn reserve(&mut self, count: usize, src: &Source, span: Range<usize>) -> Result<()> {
        let total = self
            .triangles
            .len()
            .saturating_add(self.motion.keys.len())
            .saturating_add(count);
        if total > MAX_TRIANGLES {
            return Err(src.at(
                span,
                format!(
                    "the scene would have {total} triangles, above the limit of {MAX_TRIANGLES}"
                ),
            ));
        }
        self.triangles.reserve(count);
        self.shading.reserve(count);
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

    fn add(&mut self, object: &ObjectDef, material: u32, src: &Source) -> Result<()> {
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
        for pose in &poses {
            let mut g = Geometry {
                twist: pose.twist,
                ..Geometry::default()
            };
            g.add_pose(object, pose, material, src)?;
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
        self.reserve(first.triangles.len() * keys.len(), src, list_span)?;
        self.add_moving(&keys)
    }

    /// Appends one MB triangle per triangle of `keys` (the object's geometry at each key).
    fn add_moving(&mut self, keys: &[Geometry]) -> Result<()> {
        for (j, sh) in keys[0].shading.iter().enumerate() {
            let tri_keys: Vec<Triangle> = keys.iter().map(|k| k.triangles[j]).collect();
            let normals: Vec<[Vec3; 3]> = keys.iter().map(|k| k.shading[j].normals).collect();
            self.motion
                .push(&tri_keys, &normals, sh.material, sh.smooth)?;
        }
        Ok(())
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
                let mesh = mesh::load_obj(&path).map_err(|message| Error::Mesh {
                    scene: src.path.clone(),
                    mesh: path.clone(),
                    message,
                })?;
                self.reserve(mesh.faces.len(), src, rel.span())?;
                self.add_mesh(&mesh, &t, smooth, material, src, &path)?;
            }
        }
        Ok(())
    }

    fn add_mesh(
        &mut self,
        mesh: &Mesh,
        t: &Transform,
        smooth: bool,
        material: u32,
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
            self.push_world([a, b, c], n, t.flips_winding(), material);
        }
        Ok(())
    }
}

/// Reads, parses and builds the scene at `path`, or the built-in scene for `None`.
pub fn load(path: Option<&Path>, overrides: &Overrides) -> Result<Built> {
    let src = match path {
        Some(p) => Source::read(p)?,
        None => Source::builtin(),
    };
    let file = src.parse()?;
    build(&file, &src, overrides)
}
