//! The TOML scene format.
//!
//! Every table rejects unknown keys, every number must be finite, and every value is checked
//! against its range while it is parsed, so an error carries the line and column of the value at
//! fault. The format is documented, with a complete example, in `docs/scene-format.md`. Later
//! features add optional keys whose defaults keep existing scenes rendering as before.

use crate::error::{Error, Location, Result};
use fuji_kernel::scene::{MAX_DEPTH, MAX_SHADOW_RAYS, MAX_SPP, MAX_SUBSAMPLES};
use fuji_kernel::shapes::MAX_ICOSPHERE_LEVEL;
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use toml::Spanned;

/// The largest width or height accepted.
pub const MAX_SIDE: u32 = 65_536;

/// A whole scene file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Render settings.
    #[serde(default)]
    pub render: RenderDef,
    /// The camera.
    pub camera: CameraDef,
    /// Named materials; objects refer to them by name.
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialDef>,
    /// Lights.
    #[serde(default)]
    pub lights: Vec<LightDef>,
    /// Objects.
    #[serde(default)]
    pub objects: Vec<ObjectDef>,
    /// The acceleration grid.
    #[serde(default)]
    pub grid: GridDef,
    /// Photon maps.
    #[serde(default)]
    pub photons: PhotonsDef,
}

/// `[photons]`: photon maps (none unless `count` is given).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhotonsDef {
    /// Photons emitted from the lights; 0 for none.
    pub count: Int<0, 100_000_000>,
    /// Photons per radiance estimate.
    pub gather: Int<1, 256>,
    /// The search radius of an estimate.
    pub radius: Positive,
    /// The most bounces of a photon.
    pub max_bounces: Int<0, MAX_DEPTH>,
    /// Final gathering: `off`, or how its rays' landing points read the global map.
    pub final_gather: FinalGatherDef,
    /// Gather rays per shaded diffuse point.
    pub gather_rays: Int<1, { fuji_kernel::photon::MAX_GATHER_RAYS }>,
    /// Irradiance is precomputed at every this many photons of the global map.
    pub irradiance_every: Int<1, { crate::photons::MAX_IRRADIANCE_EVERY }>,
}

/// `final_gather`: how the light after a diffuse bounce reaches a shaded diffuse point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FinalGatherDef {
    /// No final gathering: the global map is read at the point itself.
    #[default]
    Off,
    /// Gather rays whose landing points read precomputed irradiance.
    Precomputed,
    /// Gather rays whose landing points make a `k`-nearest estimate.
    Estimate,
}

impl Default for PhotonsDef {
    fn default() -> Self {
        Self {
            count: Int(0),
            gather: Int(64),
            radius: Positive(0.25),
            max_bounces: Int(16),
            final_gather: FinalGatherDef::Off,
            gather_rays: Int(64),
            irradiance_every: Int(4),
        }
    }
}

/// `[grid]`: how finely the Fuji grid divides space.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GridDef {
    /// A factor on the measured default cell densities (cells per triangle).
    pub density: Positive,
    /// Slabs of the shutter the moving triangles get a grid each for.
    pub time_slabs: TimeSlabsDef,
    /// Whether objects keyed by whole transforms get a grid of their rest pose.
    pub rest_poses: bool,
    /// Whether the first lights get a grid of the static triangles that can block their shadow
    /// rays ([`fuji_kernel::casters`]).
    pub casters: bool,
}

impl Default for GridDef {
    fn default() -> Self {
        Self {
            density: Positive(1.0),
            time_slabs: TimeSlabsDef::Auto,
            rest_poses: true,
            casters: true,
        }
    }
}

/// `time_slabs`: `"auto"` (from the motion's size) or a count from 1 to
/// [`MAX_SLABS`](fuji_kernel::grid::MAX_SLABS).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TimeSlabsDef {
    /// As many as the motion's size asks for ([`fuji_kernel::motion::slabs_for`]).
    #[default]
    Auto,
    /// This many.
    Count(u32),
}

impl<'de> Deserialize<'de> for TimeSlabsDef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = TimeSlabsDef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "\"auto\" or an integer from 1 to {}",
                    fuji_kernel::grid::MAX_SLABS
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<TimeSlabsDef, E> {
                if v == "auto" {
                    Ok(TimeSlabsDef::Auto)
                } else {
                    Err(E::invalid_value(de::Unexpected::Str(v), &self))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<TimeSlabsDef, E> {
                match u32::try_from(v) {
                    Ok(n) if (1..=fuji_kernel::grid::MAX_SLABS).contains(&n) => {
                        Ok(TimeSlabsDef::Count(n))
                    }
                    _ => Err(E::invalid_value(de::Unexpected::Signed(v), &self)),
                }
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<TimeSlabsDef, E> {
                self.visit_i64(i64::try_from(v).unwrap_or(i64::MAX))
            }
        }
        d.deserialize_any(V)
    }
}

/// A finite number above zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Positive(pub f32);

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumVisitor)?;
        if v > 0.0 {
            Ok(Positive(v))
        } else {
            Err(de::Error::custom(format!(
                "expected a number above 0, found {v}"
            )))
        }
    }
}

/// `[render]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderDef {
    /// Image width in pixels.
    pub width: Spanned<Int<1, MAX_SIDE>>,
    /// Image height in pixels.
    pub height: Spanned<Int<1, MAX_SIDE>>,
    /// Samples per pixel.
    pub spp: Int<1, MAX_SPP>,
    /// The seed of every random number.
    pub seed: Seed,
    /// Mirror bounces after the primary hit.
    pub max_depth: Int<0, MAX_DEPTH>,
    /// Radiance of rays that leave the scene.
    pub background: Color,
    /// How ball lights pick points on their disc.
    pub disc_sampling: DiscSamplingDef,
    /// The ray tracer (`whitted`) or the reference path tracer (`path`).
    pub integrator: IntegratorDef,
    /// Path tracer: diffuse bounces after which a path still gathers light.
    pub diffuse_bounces: Int<0, MAX_DEPTH>,
    /// Path tracer: the most scattering events of a path.
    pub path_bounces: Int<0, MAX_DEPTH>,
    /// Lens samples per pixel sample (depth of field only).
    pub lens_samples: Int<1, MAX_SUBSAMPLES>,
    /// Time samples per pixel sample (motion blur only).
    pub time_samples: Int<1, MAX_SUBSAMPLES>,
}

impl Default for RenderDef {
    fn default() -> Self {
        Self {
            width: Spanned::new(0..0, Int(320)),
            height: Spanned::new(0..0, Int(180)),
            spp: Int(8),
            seed: Seed(0),
            max_depth: Int(4),
            background: Color([0.0; 3]),
            disc_sampling: DiscSamplingDef::Table,
            integrator: IntegratorDef::Whitted,
            diffuse_bounces: Int(0),
            path_bounces: Int(16),
            lens_samples: Int(1),
            time_samples: Int(1),
        }
    }
}

/// `[camera]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDef {
    /// Where the camera is.
    pub position: Point,
    /// The point it looks at.
    pub look_at: Point,
    /// Which way is up.
    #[serde(default = "default_up")]
    pub up: Point,
    /// Vertical field of view, degrees, strictly between 0 and 180.
    #[serde(default = "default_fov")]
    pub fov: Spanned<Num>,
    /// Shutter `[open, close]` in frame time (motion keys span 0 to 1); by default the whole
    /// frame.
    #[serde(default = "default_shutter")]
    pub shutter: Spanned<[Num; 2]>,
    /// The lens radius; 0 (the default) is a pinhole.
    #[serde(default)]
    pub lens_radius: NonNegative,
    /// The distance of the plane in focus, along the viewing direction; by default the
    /// distance from `position` to `look_at`.
    #[serde(default)]
    pub focal_distance: Option<Spanned<Positive>>,
}

fn default_up() -> Point {
    Point([0.0, 1.0, 0.0])
}

fn default_shutter() -> Spanned<[Num; 2]> {
    Spanned::new(0..0, [Num(0.0), Num(1.0)])
}

fn default_fov() -> Spanned<Num> {
    Spanned::new(0..0, Num(40.0))
}

/// `[materials.NAME]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDef {
    /// Lambertian albedo.
    #[serde(default = "default_diffuse")]
    pub diffuse: Albedo,
    /// Mirror reflectance.
    #[serde(default)]
    pub mirror: Albedo,
    /// Gloss: the half-angle in degrees of the cone reflections are jittered in, below 90.
    #[serde(default)]
    pub gloss: GlossAngle,
    /// Transmittance of a dielectric; 0 (the default) is opaque.
    #[serde(default)]
    pub transmission: Albedo,
    /// Index of refraction of a dielectric.
    #[serde(default = "default_ior")]
    pub ior: Positive,
    /// The Fresnel term of a dielectric.
    #[serde(default)]
    pub fresnel: FresnelDef,
    /// The fake caustic a dielectric casts into its shadow.
    #[serde(default)]
    pub caustics: CausticsDef,
}

/// `caustics = "none" | "one" | "two"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CausticsDef {
    /// An ordinary shadow (the default).
    #[default]
    None,
    /// Mode one: the shadow ray against the refractor's normal.
    One,
    /// Mode two: the shadow ray against its refraction.
    Two,
}

fn default_ior() -> Positive {
    Positive(1.5)
}

/// Which Fresnel reflectance a dielectric uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FresnelDef {
    /// The exact unpolarized dielectric term (the default).
    #[default]
    Exact,
    /// Schlick's approximation.
    Schlick,
}

/// A gloss angle in degrees, in `[0, 90)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GlossAngle(pub f32);

impl<'de> Deserialize<'de> for GlossAngle {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumVisitor)?;
        if (0.0..90.0).contains(&v) {
            Ok(GlossAngle(v))
        } else {
            Err(de::Error::custom(format!(
                "expected an angle from 0 to below 90 degrees, found {v}"
            )))
        }
    }
}

fn default_diffuse() -> Albedo {
    Albedo([0.5; 3])
}

/// `[[lights]]`: a point light, or a ball light when `radius` is above 0.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDef {
    /// Where the light's centre is.
    pub position: Point,
    /// Radiant intensity, W/sr, one number or per channel.
    pub intensity: Color,
    /// The ball's radius; none or 0 for a point light.
    #[serde(default)]
    pub radius: Option<Spanned<NonNegative>>,
    /// Shadow rays per shading point for a ball light.
    #[serde(default = "default_shadow_rays")]
    pub shadow_rays: Int<1, MAX_SHADOW_RAYS>,
}

fn default_shadow_rays() -> Int<1, MAX_SHADOW_RAYS> {
    Int(16)
}

/// A finite number at or above zero.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct NonNegative(pub f32);

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = d.deserialize_any(NumVisitor)?;
        if v >= 0.0 {
            Ok(NonNegative(v))
        } else {
            Err(de::Error::custom(format!(
                "expected a number at or above 0, found {v}"
            )))
        }
    }
}

/// How ball lights pick points on their disc.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DiscSamplingDef {
    /// The evenly spread disc table (the default).
    #[default]
    Table,
    /// Independent uniform points (for comparison).
    Random,
}

/// Which integrator renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorDef {
    /// The ray tracer (the default).
    #[default]
    Whitted,
    /// The reference path tracer.
    Path,
}

/// The kinds of object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// A Wavefront OBJ file.
    Mesh,
    /// The unit square in the plane y = 0, facing +y.
    Quad,
    /// The unit cube centred on the origin.
    Cube,
    /// The unit sphere as a subdivided icosahedron.
    Icosphere,
}

/// `[[objects]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectDef {
    /// What it is.
    pub shape: Spanned<Shape>,
    /// The OBJ file of a mesh, relative to the scene file.
    #[serde(default)]
    pub path: Option<Spanned<String>>,
    /// The subdivision level of an icosphere.
    #[serde(default)]
    pub subdivisions: Option<Spanned<Int<0, MAX_ICOSPHERE_LEVEL>>>,
    /// Interpolated normals (default: on for meshes and icospheres).
    #[serde(default)]
    pub smooth: Option<bool>,
    /// The name of a material in `[materials]`; without it, grey diffuse.
    #[serde(default)]
    pub material: Option<Spanned<String>>,
    /// Placement.
    #[serde(default)]
    pub transform: Option<Spanned<TransformDef>>,
    /// Keyframes over the frame, for motion blur.
    #[serde(default)]
    pub motion: Option<Spanned<MotionDef>>,
}

/// `motion = { ... }`: keys spread evenly over the frame, time 0 to 1 (the camera's shutter picks
/// the part of the frame an image integrates). Exactly one kind of key list; two keys interpolate
/// linearly, three or more follow a Catmull-Rom spline.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionDef {
    /// The object's whole transform at each key, instead of `transform`.
    #[serde(default)]
    pub transforms: Option<Spanned<Vec<TransformDef>>>,
    /// A mesh's OBJ file at each key, instead of `path`: the same faces, moved vertices.
    #[serde(default)]
    pub meshes: Option<Spanned<Vec<Spanned<String>>>>,
    /// A twist about the vertical through the object's centre (a mesh's bounds' centre) at each
    /// key, degrees per unit of height, applied before `transform`.
    #[serde(default)]
    pub twist: Option<Spanned<Vec<Num>>>,
}

/// `transform = { ... }`: scale, then rotate about x, y, z (degrees), then translate.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransformDef {
    /// Translation.
    pub translate: Point,
    /// Rotation about x, then y, then z, degrees.
    pub rotate: Point,
    /// Scale, one number or per axis; no component may be zero.
    pub scale: Scale,
}

impl Default for TransformDef {
    fn default() -> Self {
        Self {
            translate: Point([0.0; 3]),
            rotate: Point([0.0; 3]),
            scale: Scale([1.0; 3]),
        }
    }
}

/// A finite number.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Num(pub f32);

/// An integer in `[MIN, MAX]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Int<const MIN: u32, const MAX: u32>(pub u32);

/// A non-negative integer seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Seed(pub u64);

/// Three finite numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point(pub [f32; 3]);

/// Three finite non-negative numbers, or one for all three.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Color(pub [f32; 3]);

/// Three numbers in `[0, 1]`, or one for all three.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Albedo(pub [f32; 3]);

/// Three finite non-zero numbers, or one for all three.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale(pub [f32; 3]);

fn finite_f32<E: de::Error>(v: f64) -> Result<f32, E> {
    if !v.is_finite() {
        return Err(E::custom(format!("expected a finite number, found {v}")));
    }
    if v.abs() > f64::from(f32::MAX) {
        return Err(E::custom(format!("{v} is too large for a 32-bit float")));
    }
    Ok(v as f32)
}

struct NumVisitor;

impl Visitor<'_> for NumVisitor {
    type Value = f32;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a finite number")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f32, E> {
        finite_f32(v)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f32, E> {
        finite_f32(v as f64)
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f32, E> {
        finite_f32(v as f64)
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumVisitor).map(Num)
    }
}

impl<'de, const MIN: u32, const MAX: u32> Deserialize<'de> for Int<MIN, MAX> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        if v < i64::from(MIN) || v > i64::from(MAX) {
            return Err(de::Error::custom(format!(
                "expected an integer from {MIN} to {MAX}, found {v}"
            )));
        }
        Ok(Int(v as u32))
    }
}

impl<'de> Deserialize<'de> for Seed {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(d)?;
        u64::try_from(v)
            .map(Seed)
            .map_err(|_| de::Error::custom(format!("expected a non-negative seed, found {v}")))
    }
}

/// Three numbers, or (when `scalar` is allowed) one number standing for three.
struct Triple {
    scalar: bool,
}

impl<'de> Visitor<'de> for Triple {
    type Value = [f32; 3];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        if self.scalar {
            f.write_str("a number or an array of three numbers")
        } else {
            f.write_str("an array of three numbers")
        }
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<[f32; 3], E> {
        if !self.scalar {
            return Err(E::invalid_type(de::Unexpected::Float(v), &self));
        }
        finite_f32(v).map(|v| [v; 3])
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<[f32; 3], E> {
        if !self.scalar {
            return Err(E::invalid_type(de::Unexpected::Signed(v), &self));
        }
        finite_f32(v as f64).map(|v| [v; 3])
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f32; 3], A::Error> {
        let mut out = [0.0; 3];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = seq
                .next_element::<Num>()?
                .ok_or_else(|| de::Error::invalid_length(i, &self))?
                .0;
        }
        if seq.next_element::<de::IgnoredAny>()?.is_some() {
            return Err(de::Error::invalid_length(4, &self));
        }
        Ok(out)
    }
}

fn triple<'de, D: Deserializer<'de>>(
    d: D,
    scalar: bool,
    ok: impl Fn(f32) -> bool,
    what: &str,
) -> Result<[f32; 3], D::Error> {
    let v = d.deserialize_any(Triple { scalar })?;
    if let Some(bad) = v.iter().find(|x| !ok(**x)) {
        return Err(de::Error::custom(format!("expected {what}, found {bad}")));
    }
    Ok(v)
}

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        triple(d, false, |_| true, "a finite number").map(Point)
    }
}

impl<'de> Deserialize<'de> for Color {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        triple(d, true, |x| x >= 0.0, "a non-negative number").map(Color)
    }
}

impl<'de> Deserialize<'de> for Albedo {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        triple(
            d,
            true,
            |x| (0.0..=1.0).contains(&x),
            "a number from 0 to 1",
        )
        .map(Albedo)
    }
}

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        triple(d, true, |x| x != 0.0, "a non-zero scale").map(Scale)
    }
}

/// Parses scene `source`, read from `path`; errors carry line and column.
pub fn parse(source: &str, path: &Path) -> Result<SceneFile> {
    toml::from_str(source).map_err(|e| {
        let offset = e.span().map_or(0, |s| s.start);
        Error::Scene {
            location: Location::of_offset(path, source, offset),
            message: e.message().trim().to_string(),
        }
    })
}
