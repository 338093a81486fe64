//! Directions leaving a surface, shared by the ray tracer, the path tracer and photon tracing:
//! mirror reflection (about the shading normal, or the geometric one where the shading normal
//! would send the ray below the surface), the normal a dielectric bends and reflects about (the
//! same choice for both of its directions), angular jitter for gloss, and cosine-distributed
//! diffuse directions.

use crate::basis::Basis;
use crate::disc::concentric;
use crate::fresnel;
use crate::material::Material;
use crate::sampler::{BOUNCE_GLOSS, PixelSampler};
use glam::Vec3;

/// The mirror image of direction `d` about the unit normal `n`.
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d.reflect(n)
}

/// The mirror direction of `d` about the shading normal `ns`, or about the geometric normal `ng`
/// (both facing the incoming side) when the first would leave below the surface; not normalized.
pub fn mirror(d: Vec3, ns: Vec3, ng: Vec3) -> Vec3 {
    let r = reflect(d, ns);
    if r.dot(ng) > 0.0 { r } else { reflect(d, ng) }
}

/// The unit normal a dielectric refracts and reflects the unit direction `d` about, and takes
/// its Fresnel cosine from (index ratio `eta`), with the refracted direction about it (`None`
/// past the critical angle): the shading normal `ns`, unless its reflection would leave below
/// the geometric surface `ng` or its refraction would not cross it (both normals facing the
/// incoming side); then `ng`, as for a flat facet. One normal for both directions keeps the split
/// between them consistent; flat shading (`ns == ng`) is unchanged.
pub fn interface_normal(d: Vec3, ns: Vec3, ng: Vec3, eta: f32) -> (Vec3, Option<Vec3>) {
    if ns != ng {
        let refracted = fresnel::refract(d, ns, eta);
        let reflects_above = reflect(d, ns).dot(ng) > 0.0;
        let refracts_below = refracted.is_none_or(|t| t.dot(ng) < 0.0);
        if reflects_above && refracts_below {
            return (ns, refracted);
        }
    }
    (ng, fresnel::refract(d, ng, eta))
}

/// The unit direction `d` tilted towards the point `p` of the unit disc placed on the plane
/// orthogonal to `d` and scaled by `tan_angle`: it lies within the cone of that half-angle around
/// `d` (angular jitter, for glossy reflection and refraction).
pub fn jitter_direction(d: Vec3, tan_angle: f32, p: [f32; 2]) -> Vec3 {
    if !(tan_angle > 0.0) {
        return d;
    }
    let frame = Basis::from_normal(d);
    (d + (frame.tangent * p[0] + frame.bitangent * p[1]) * tan_angle).normalize_or(d)
}

/// The unit direction `dir` jittered by `material`'s gloss (unchanged without gloss); a
/// jittered direction that leaves the side `side` points to falls back to `dir`.
pub(crate) fn glossy(
    dir: Vec3,
    side: Vec3,
    material: &Material,
    sampler: &PixelSampler,
    depth: u32,
) -> Vec3 {
    if !(material.gloss > 0.0) {
        return dir;
    }
    let p = sampler.disc_point(PixelSampler::bounce_dim(depth, BOUNCE_GLOSS));
    let tilted = jitter_direction(dir, libm::tanf(material.gloss), p);
    if tilted.dot(side) > 0.0 { tilted } else { dir }
}

/// The unit mirror direction of `d` ([`mirror`]) jittered by `material`'s gloss, staying above
/// the surface of geometric normal `ng`: what a mirror sends a ray on along at bounce `depth`.
pub(crate) fn glossy_mirror(
    d: Vec3,
    ns: Vec3,
    ng: Vec3,
    material: &Material,
    sampler: &PixelSampler,
    depth: u32,
) -> Vec3 {
    glossy(
        mirror(d, ns, ng).normalize_or_zero(),
        ng,
        material,
        sampler,
        depth,
    )
}

/// A cosine-distributed unit vector around the unit `n`, from two uniform numbers in `[0, 1)`
/// (Malley's method: a concentric disc point lifted to the hemisphere).
pub fn cosine_around(n: Vec3, u: f32, v: f32) -> Vec3 {
    let [x, y] = concentric(u, v);
    let z = libm::sqrtf((1.0 - x * x - y * y).max(0.0));
    Basis::from_normal(n).to_world(Vec3::new(x, y, z))
}
