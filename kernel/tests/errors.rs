//! Errors that explain themselves: every kernel error prints one line of its own words, and the
//! renderer reports the real cause of a refusal.

use fuji_kernel::accel::Accel;
use fuji_kernel::camera::{Camera, CameraError};
use fuji_kernel::grid::GridError;
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::motion::MotionError;
use fuji_kernel::normals::NormalsError;
use fuji_kernel::photon::kdtree::KdTreeError;
use fuji_kernel::raster::{RasterError, TileBuffers};
use fuji_kernel::render::{RenderError, Tile, render_tile_scanline};
use fuji_kernel::scene::{Scene, SceneError, Settings, Shading};
use fuji_kernel::shapes::quad;
use fuji_kernel::transform::TransformError;
use glam::Vec3;

#[track_caller]
fn one_line(e: &dyn core::error::Error) {
    let text = e.to_string();
    let debug = format!("{e:?}");
    assert!(
        !text.is_empty() && !text.contains('\n'),
        "{debug}: {text:?}"
    );
    assert_ne!(text, debug, "{debug} prints its Debug form");
    assert!(text.len() > 12, "{debug}: {text:?} says too little");
}

#[test]
fn every_error_prints_one_line_of_words() {
    let scene = [
        SceneError::ImageSize,
        SceneError::SampleCount,
        SceneError::Depth,
        SceneError::TooManyTriangles,
        SceneError::ShadingLength,
        SceneError::NonFiniteTriangle(3),
        SceneError::MaterialIndex(3),
        SceneError::BadMaterial(3),
        SceneError::BadLight(3),
        SceneError::BallTooSmall(3),
        SceneError::BadBackground,
        SceneError::BadJitter,
        SceneError::TooManyMoving,
        SceneError::MotionMaterialIndex(3),
        SceneError::PathDisabled,
        SceneError::PhotonsDisabled,
        SceneError::BadPhotonGather,
        SceneError::BadFinalGather,
        SceneError::CameraSize {
            camera: [4, 4],
            settings: [8, 2],
        },
    ];
    for e in &scene {
        one_line(e);
    }
    assert!(SceneError::NonFiniteTriangle(37).to_string().contains("37"));
    let camera = [
        CameraError::NotFinite,
        CameraError::NoDirection,
        CameraError::DegenerateUp,
        CameraError::FieldOfView,
        CameraError::EmptyImage,
        CameraError::Shutter,
        CameraError::Lens,
        CameraError::LensDisabled,
    ];
    for e in &camera {
        one_line(e);
    }
    let raster = RasterError::BufferLength {
        expected: 16,
        actual: [16, 16, 3, 16],
    };
    for e in [RasterError::TileOutOfImage, raster] {
        one_line(&e);
    }
    for e in [
        RenderError::TileOutOfImage,
        RenderError::Raster(raster),
        RenderError::BufferLength {
            expected: 12,
            actual: 5,
        },
    ] {
        one_line(&e);
    }
    for e in [
        GridError::TooLarge,
        GridError::StorageTooSmall,
        GridError::BadParams,
    ] {
        one_line(&e);
    }
    for e in [
        MotionError::Range(2),
        MotionError::NonFinite(2),
        MotionError::Normals(2),
        MotionError::TooMany,
        MotionError::Disabled,
    ] {
        one_line(&e);
    }
    for e in [NormalsError::OutputLength, NormalsError::IndexOutOfRange(9)] {
        one_line(&e);
    }
    for e in [TransformError::NotFinite, TransformError::ZeroScale] {
        one_line(&e);
    }
    one_line(&KdTreeError::TooDeep);
    // The scanline pass's cause is the source of the render error.
    let e = RenderError::Raster(raster);
    let source = core::error::Error::source(&e).map(ToString::to_string);
    assert_eq!(source, Some(raster.to_string()));
}

/// A lit floor: the scene every test here refuses or accepts.
struct Floor {
    tris: [fuji_kernel::triangle::Triangle; 2],
    shading: [Shading; 2],
    materials: [Material; 1],
    lights: [Light; 1],
}

impl Floor {
    fn new() -> Self {
        Self {
            tris: quad(),
            shading: [Shading::flat(0); 2],
            materials: [Material::DEFAULT],
            lights: [Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::splat(4.0))],
        }
    }

    /// A pinhole camera above the floor for a `w x h` image, open over `shutter`.
    fn camera(w: u32, h: u32, shutter: [f32; 2]) -> Camera {
        Camera::look_at(
            Vec3::new(0.0, 1.0, 0.01),
            Vec3::ZERO,
            Vec3::Y,
            40.0,
            w,
            h,
            shutter,
        )
        .unwrap()
    }

    fn scene(&self, camera: Camera, settings: Settings) -> Result<Scene<'_>, SceneError> {
        Scene::new(
            &self.tris,
            &self.shading,
            &self.materials,
            &self.lights,
            camera,
            settings,
            Accel::Brute,
        )
    }
}

/// The camera and the settings must agree on the image size.
#[test]
fn a_camera_for_another_image_size_is_refused() {
    let floor = Floor::new();
    let settings = Settings {
        width: 8,
        height: 4,
        spp: 1,
        ..Settings::DEFAULT
    };
    let wrong = floor.scene(Floor::camera(4, 8, [0.0; 2]), settings);
    assert_eq!(
        wrong.err(),
        Some(SceneError::CameraSize {
            camera: [4, 8],
            settings: [8, 4],
        })
    );
    assert!(floor.scene(Floor::camera(8, 4, [0.0; 2]), settings).is_ok());
}

/// A ball light whose radiance, intensity / (pi r^2), is beyond f32 is refused (it made the path
/// tracer's samples NaN where an intensity channel was 0); a small ball within range, and the same
/// intensity as a point light, are accepted.
#[test]
fn a_ball_too_small_for_its_intensity_is_refused() {
    let mut floor = Floor::new();
    let settings = Settings {
        width: 4,
        height: 4,
        spp: 1,
        ..Settings::DEFAULT
    };
    let camera = Floor::camera(4, 4, [0.0; 2]);
    let red = Vec3::new(1.0, 0.0, 0.0);
    for (radius, intensity, ok) in [
        (1e-25f32, red, false),
        (1e-19, Vec3::splat(f32::MAX), false),
        (1e-19, red, true),
        (0.0, Vec3::splat(f32::MAX), true),
    ] {
        floor.lights = [Light::ball(Vec3::new(0.0, 2.0, 0.0), intensity, radius, 4)];
        let result = floor.scene(camera, settings);
        assert_eq!(
            result.as_ref().err(),
            (!ok).then_some(&SceneError::BallTooSmall(0)),
            "radius {radius}, intensity {intensity}"
        );
    }
}

/// Scanline buffers of the wrong length are reported as such, not as a tile outside the image.
#[test]
fn the_scanline_pass_reports_its_own_cause() {
    let floor = Floor::new();
    let settings = Settings {
        width: 4,
        height: 4,
        spp: 2,
        max_depth: 0,
        ..Settings::DEFAULT
    };
    let scene = floor
        .scene(Floor::camera(4, 4, [0.0; 2]), settings)
        .unwrap();
    let tile = Tile {
        x: 0,
        y: 0,
        width: 4,
        height: 4,
    };
    let n = 4 * 4 * 2;
    let (mut samples, mut depth, mut visible) =
        (vec![[0i64; 2]; n], vec![0.0f64; n - 1], vec![0u32; n]);
    let mut offsets = vec![[0f32; 2]; n];
    let mut buffers = TileBuffers {
        samples: &mut samples,
        offsets: &mut offsets,
        depth: &mut depth,
        visible: &mut visible,
    };
    let mut out = vec![0.0f32; tile.buffer_len()];
    let result = render_tile_scanline(&scene, tile, &[0, 1], &mut buffers, &mut out);
    assert_eq!(
        result.err(),
        Some(RenderError::Raster(RasterError::BufferLength {
            expected: n,
            actual: [n, n, n - 1, n],
        }))
    );
}

/// Lens and time samples multiply the camera rays only where they are used: a pinhole camera
/// ignores the lens samples, a static scene the time samples.
#[test]
fn ignored_subsamples_do_not_count_against_the_limit() {
    use fuji_kernel::motion::{Motion, MotionTriangle, STORED, Span, bound_motion, spans_for};
    use fuji_kernel::scene::MAX_SPP;
    let floor = Floor::new();
    let many = Settings {
        width: 4,
        height: 4,
        spp: MAX_SPP,
        lens_samples: 2,
        time_samples: 2,
        ..Settings::DEFAULT
    };
    let camera = Floor::camera(4, 4, [0.0, 1.0]);
    let pinhole = floor.scene(camera, many);
    assert!(pinhole.is_ok(), "{:?}", pinhole.err());
    let lens = camera.with_lens(0.1, 1.0).unwrap();
    let refused = floor.scene(lens, many);
    assert_eq!(refused.err(), Some(SceneError::SampleCount));
    // Moving geometry makes the time samples count.
    let moved = fuji_kernel::triangle::Triangle {
        v: floor.tris[0].v.map(|p| p + Vec3::X),
    };
    let keys = [floor.tris[0], moved];
    let per = spans_for(&keys);
    let mut spans = vec![Span::ZERO; per as usize];
    let bound = bound_motion(&keys, per, &mut spans).unwrap();
    let m = [MotionTriangle {
        first_key: 0,
        keys: 2,
        rest: STORED,
        first_normal: 0,
        first_span: 0,
        spans: per,
        bound,
        material: 0,
        smooth: false,
    }];
    let motion = Motion::new(&m, &keys, &[], &spans).unwrap();
    let still = floor.scene(camera, many).unwrap();
    assert_eq!(
        still.with_motion(motion, Accel::Brute).err(),
        Some(SceneError::SampleCount)
    );
    let fewer = Settings {
        spp: MAX_SPP / 2,
        ..many
    };
    let still = floor.scene(camera, fewer).unwrap();
    assert!(still.with_motion(motion, Accel::Brute).is_ok());
}
