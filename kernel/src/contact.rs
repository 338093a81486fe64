//! Where a ray meets a surface, as every integrator sees it: the point, the normals turned to the
//! incoming side, the offset origin of rays that leave, and the indices on both sides. The ray
//! tracer ([`shade`](crate::shade)), the path tracer and photon tracing all start a bounce here,
//! so the three agree on what a hit is, bit for bit.

use crate::material::Material;
use crate::media::Media;
use crate::offset::offset_origin;
use crate::ray::Ray;
use crate::scene::Surface;
use crate::triangle::{Facing, Hit, unit_normal};
use glam::Vec3;

/// The most index-matched interfaces one path passes straight through.
const MAX_PASSES: u32 = 1024;

/// What the integrators need of the surface a ray hit: the point, the geometric normal turned
/// to face the incoming ray, the shading normal in the same hemisphere, the offset origin of rays
/// leaving on that side, which side was hit, and the indices on the incident and the far side
/// (for a dielectric).
pub(crate) struct Contact {
    pub p: Vec3,
    pub ng: Vec3,
    pub ns: Vec3,
    pub origin: Vec3,
    pub entering: bool,
    pub n1: f32,
    pub n2: f32,
}

impl Contact {
    /// The contact of `ray` with `surface` at `hit`, inside `media`.
    #[inline(always)]
    pub fn new(surface: &Surface, hit: &Hit, ray: &Ray, media: &Media) -> Self {
        let tri = &surface.triangle;
        let wo = -ray.dir;
        let p = tri.point(hit.b);
        // A hit triangle has non-zero area along the ray, but its normal can still underflow.
        let ng = unit_normal(tri).unwrap_or(wo.normalize_or_zero());
        let ng = if ng.dot(wo) < 0.0 { -ng } else { ng };
        let entering = hit.facing == Facing::Front;
        let n2 = if entering {
            surface.material.ior
        } else {
            media.outside()
        };
        let ns = surface.shading.normal_at(hit.b, ng);
        Self {
            p,
            ng,
            ns,
            origin: offset_origin(p, ng),
            entering,
            n1: media.current(),
            n2,
        }
    }

    /// Whether the surface is an interface between equal indices, which is none: the ray goes
    /// on, bit for bit as if the surface were not there.
    pub fn is_index_matched(&self, material: &Material) -> bool {
        material.is_dielectric() && self.n1 == self.n2
    }

    /// The ray that goes on through an index-matched interface hit at `t`, the media updated and
    /// the passage counted, while `passes` is below [`MAX_PASSES`]; `None` for any other surface.
    pub fn pass_through(
        &self,
        material: &Material,
        ray: &Ray,
        t: f32,
        media: &mut Media,
        passes: &mut u32,
    ) -> Option<Ray> {
        if !self.is_index_matched(material) || *passes >= MAX_PASSES {
            return None;
        }
        *passes += 1;
        media.cross(self.entering, material.ior);
        Some(Ray { tmin: t, ..*ray })
    }
}
