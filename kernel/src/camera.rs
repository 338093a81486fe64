//! The camera: a pinhole, or a thin lens for depth of field.
//!
//! A camera looks from `position` towards `target` with a vertical field of view. Pixel `(x, y)`
//! covers `[x, x + 1) x [y, y + 1)` in raster space, `y` growing downwards. The shutter is open
//! over `[open, close]`; each ray carries its instant.
//!
//! With a lens of radius `R` focused at distance `f` (measured along the viewing direction), a
//! primary ray starts at a point of the lens disc around the camera position and passes through
//! the point where the pinhole ray meets the focal plane. Points on the focal plane stay sharp; a
//! point at depth `d` is spread over a disc of radius `R |f - d| / f` (the thin-lens circle of
//! confusion, measured at that depth). A lens of radius 0 is the pinhole, bit for bit.

use crate::ray::Ray;
use glam::Vec3;

/// Why a camera could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum CameraError {
    /// A coordinate or angle is NaN or infinite.
    NotFinite,
    /// `position == target`: no viewing direction.
    NoDirection,
    /// `up` is zero or parallel to the viewing direction.
    DegenerateUp,
    /// The field of view is not strictly between 0 and 180 degrees.
    FieldOfView,
    /// Width or height is zero.
    EmptyImage,
    /// The shutter closes before it opens.
    Shutter,
    /// The lens radius is negative or not finite, or the focal distance is not above 0.
    Lens,
    /// A lens was asked of a kernel built without the `dof` feature.
    LensDisabled,
}

impl core::fmt::Display for CameraError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NotFinite => f.write_str("a camera coordinate or angle is NaN or infinite"),
            Self::NoDirection => f.write_str("the camera looks at its own position"),
            Self::DegenerateUp => {
                f.write_str("the up vector is zero or parallel to the viewing direction")
            }
            Self::FieldOfView => {
                f.write_str("the field of view is not strictly between 0 and 180 degrees")
            }
            Self::EmptyImage => f.write_str("the image width or height is zero"),
            Self::Shutter => f.write_str("the shutter closes before it opens"),
            Self::Lens => f.write_str(
                "the lens radius is negative or not finite, or the focal distance is not above 0",
            ),
            Self::LensDisabled => {
                f.write_str("depth of field is not in this kernel (feature `dof` off)")
            }
        }
    }
}

impl core::error::Error for CameraError {}

/// A pinhole camera bound to an image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    position: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    inv_width: f32,
    inv_height: f32,
    shutter: [f32; 2],
    right_unit: Vec3,
    up_unit: Vec3,
    lens_radius: f32,
    focal_distance: f32,
    half_width: f32,
    half_height: f32,
    size: [f32; 2],
    pixels: [u32; 2],
}

impl Camera {
    /// A camera at `position` looking at `target`, `up` giving the vertical, with vertical field of
    /// view `fov_degrees`, for an image of `width x height` pixels and a shutter `[open, close]`.
    pub fn look_at(
        position: Vec3,
        target: Vec3,
        up: Vec3,
        fov_degrees: f32,
        width: u32,
        height: u32,
        shutter: [f32; 2],
    ) -> Result<Self, CameraError> {
        let finite = position.is_finite()
            && target.is_finite()
            && up.is_finite()
            && fov_degrees.is_finite()
            && shutter.iter().all(|s| s.is_finite());
        if !finite {
            return Err(CameraError::NotFinite);
        }
        if width == 0 || height == 0 {
            return Err(CameraError::EmptyImage);
        }
        if !(fov_degrees > 0.0 && fov_degrees < 180.0) {
            return Err(CameraError::FieldOfView);
        }
        if !(shutter[0] <= shutter[1]) {
            return Err(CameraError::Shutter);
        }
        let forward = (target - position)
            .try_normalize()
            .ok_or(CameraError::NoDirection)?;
        let right = forward
            .cross(up)
            .try_normalize()
            .ok_or(CameraError::DegenerateUp)?;
        let true_up = right.cross(forward);
        let half = libm::tanf(fov_degrees * (core::f32::consts::PI / 360.0));
        let aspect = width as f32 / height as f32;
        Ok(Self {
            position,
            forward,
            right: right * (half * aspect),
            up: true_up * half,
            inv_width: 1.0 / width as f32,
            inv_height: 1.0 / height as f32,
            shutter,
            right_unit: right,
            up_unit: true_up,
            lens_radius: 0.0,
            focal_distance: 1.0,
            half_width: half * aspect,
            half_height: half,
            size: [width as f32, height as f32],
            pixels: [width, height],
        })
    }

    /// The same camera with a thin lens of `radius` focused at `focal_distance`.
    pub fn with_lens(self, radius: f32, focal_distance: f32) -> Result<Self, CameraError> {
        if !(radius.is_finite()
            && radius >= 0.0
            && focal_distance.is_finite()
            && focal_distance > 0.0)
        {
            return Err(CameraError::Lens);
        }
        if radius > 0.0 && !cfg!(feature = "dof") {
            return Err(CameraError::LensDisabled);
        }
        Ok(Self {
            lens_radius: radius,
            focal_distance,
            ..self
        })
    }

    /// Whether rays leave a lens rather than a pinhole.
    pub fn has_lens(&self) -> bool {
        cfg!(feature = "dof") && self.lens_radius > 0.0
    }

    /// The unit viewing direction.
    pub fn forward(&self) -> Vec3 {
        self.forward
    }

    /// The camera's position.
    pub fn position(&self) -> Vec3 {
        self.position
    }

    /// The lens radius (0 for a pinhole).
    pub fn lens_radius(&self) -> f32 {
        if self.has_lens() {
            self.lens_radius
        } else {
            0.0
        }
    }

    /// The shutter interval `[open, close]`.
    pub fn shutter(&self) -> [f32; 2] {
        self.shutter
    }

    /// The instant at fraction `u` in `[0, 1)` of the shutter interval.
    pub fn time(&self, u: f32) -> f32 {
        self.shutter[0] + (self.shutter[1] - self.shutter[0]) * u
    }

    /// The view-space coordinates of `p`: along the right, up and viewing directions, measured
    /// from the camera's position.
    pub fn to_view(&self, p: Vec3) -> Vec3 {
        let d = p - self.position;
        Vec3::new(
            d.dot(self.right_unit),
            d.dot(self.up_unit),
            d.dot(self.forward),
        )
    }

    /// [`Camera::to_view`] in `f64`, for a point whose `f32` view coordinates would overflow
    /// (its distance from the camera, or a coordinate, near `f32::MAX`).
    pub fn to_view_f64(&self, p: Vec3) -> [f64; 3] {
        let d = p.as_dvec3() - self.position.as_dvec3();
        [
            d.dot(self.right_unit.as_dvec3()),
            d.dot(self.up_unit.as_dvec3()),
            d.dot(self.forward.as_dvec3()),
        ]
    }

    /// The raster position (pixel units, `y` down) of a view-space point in front of the camera
    /// (`v.z > 0`), in `f64`: the inverse of [`Camera::ray`]'s mapping, up to rounding.
    pub fn view_to_raster(&self, v: [f64; 3]) -> [f64; 2] {
        self.view_to_raster_inv(v, 1.0 / v[2])
    }

    /// [`Camera::view_to_raster`] given `inv_z = 1 / v.z`.
    #[inline]
    pub fn view_to_raster_inv(&self, v: [f64; 3], inv_z: f64) -> [f64; 2] {
        let sx = v[0] * inv_z / f64::from(self.half_width);
        let sy = v[1] * inv_z / f64::from(self.half_height);
        [
            (sx + 1.0) * 0.5 * f64::from(self.size[0]),
            (1.0 - sy) * 0.5 * f64::from(self.size[1]),
        ]
    }

    /// The image size in pixels, as numbers.
    pub fn image_size(&self) -> [f32; 2] {
        self.size
    }

    /// The width and height of the image the camera was made for, in pixels.
    pub fn pixels(&self) -> [u32; 2] {
        self.pixels
    }

    /// The primary ray through raster position `(x, y)` (pixel units, `y` down) at shutter
    /// fraction `time_u`. The direction is normalized, so `t` is a distance.
    pub fn ray(&self, x: f32, y: f32, time_u: f32) -> Ray {
        let sx = 2.0 * x * self.inv_width - 1.0;
        let sy = 1.0 - 2.0 * y * self.inv_height;
        let dir = (self.forward + self.right * sx + self.up * sy).normalize_or_zero();
        Ray::new(self.position, dir).at_time(self.time(time_u))
    }

    /// The primary ray through raster position `(x, y)` from the point `lens` of the unit disc
    /// (scaled to the lens). Without a lens, exactly [`Camera::ray`].
    pub fn lens_ray(&self, x: f32, y: f32, time_u: f32, lens: [f32; 2]) -> Ray {
        let pinhole = self.ray(x, y, time_u);
        if !self.has_lens() {
            return pinhole;
        }
        let along = pinhole.dir.dot(self.forward);
        if !(along > 0.0) {
            return pinhole;
        }
        let focus = self.position + pinhole.dir * (self.focal_distance / along);
        let origin =
            self.position + (self.right_unit * lens[0] + self.up_unit * lens[1]) * self.lens_radius;
        let dir = (focus - origin).normalize_or_zero();
        Ray::new(origin, dir).at_time(pinhole.time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at(
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            90.0,
            200,
            100,
            [0.0, 1.0],
        )
        .unwrap()
    }

    #[test]
    fn centre_ray_looks_at_target() {
        let r = camera().ray(100.0, 50.0, 0.5);
        assert!((r.dir - -Vec3::Z).length() < 1e-6);
        assert_eq!(r.time, 0.5);
    }

    #[test]
    fn corners_follow_field_of_view() {
        // 90 degrees vertical: the top edge is at 45 degrees; the aspect is 2.
        let r = camera().ray(200.0, 0.0, 0.0);
        let expected = Vec3::new(2.0, 1.0, -1.0).normalize();
        assert!((r.dir - expected).length() < 1e-6, "{}", r.dir);
    }

    #[test]
    fn rejects_bad_input() {
        let ok = |p, t, u, f, w, h, s| Camera::look_at(p, t, u, f, w, h, s).err();
        let z = Vec3::ZERO;
        let p = Vec3::Z;
        assert_eq!(
            ok(p, z, Vec3::Y, 0.0, 1, 1, [0.0, 0.0]),
            Some(CameraError::FieldOfView)
        );
        assert_eq!(
            ok(p, z, Vec3::Y, 180.0, 1, 1, [0.0, 0.0]),
            Some(CameraError::FieldOfView)
        );
        assert_eq!(
            ok(p, p, Vec3::Y, 40.0, 1, 1, [0.0, 0.0]),
            Some(CameraError::NoDirection)
        );
        assert_eq!(
            ok(p, z, Vec3::Z, 40.0, 1, 1, [0.0, 0.0]),
            Some(CameraError::DegenerateUp)
        );
        assert_eq!(
            ok(p, z, Vec3::Y, 40.0, 0, 1, [0.0, 0.0]),
            Some(CameraError::EmptyImage)
        );
        assert_eq!(
            ok(p, z, Vec3::Y, 40.0, 1, 1, [1.0, 0.0]),
            Some(CameraError::Shutter)
        );
        assert_eq!(
            ok(Vec3::NAN, z, Vec3::Y, 40.0, 1, 1, [0.0, 0.0]),
            Some(CameraError::NotFinite)
        );
    }
}
