"""Mitsuba 3 `scalar_rgb` `direct` on the bunny-on-a-floor scene of mitsuba_bunny.toml, for the
end-to-end comparison in docs/performance.md.

    mitsuba_bunny.py MESH.obj SPP OUT.exr

One light sample per pixel sample (fuji's direct light with a point light), the mesh with face
normals as fuji's `smooth = false`, the floor as fuji's unit quad (a Mitsuba rectangle turned onto
the xz-plane and halved) scaled by 10, a box pixel filter. Renders three times on the calling
thread (run it under `taskset -c 1`), prints the best time and writes the last image as linear
RGB to OUT.exr, for `fuji compare`. Adapted from the project's shared peers folder
(`peers/mitsuba_bunny.py`), which wrote an sRGB PNG with imageio instead.
"""
import sys, time
import numpy as np
import OpenEXR
import mitsuba as mi

mi.set_variant("scalar_rgb")
from mitsuba import ScalarTransform4f as T

mesh, spp, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
clay = {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.68, 0.55]}}
scene = mi.load_dict({
    "type": "scene",
    "integrator": {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
    "sensor": {"type": "perspective", "fov": 38, "fov_axis": "y",
               "to_world": T().look_at(origin=[0, 1.05, 2.6], target=[0, 0.8, 0], up=[0, 1, 0]),
               "film": {"type": "hdrfilm", "width": 512, "height": 512, "rfilter": {"type": "box"},
                        "pixel_format": "rgb"},
               "sampler": {"type": "independent", "sample_count": spp}},
    "mesh": {"type": "obj", "filename": mesh, "face_normals": True, "bsdf": clay,
             "to_world": T().translate([0.17, -0.2, 0]) @ T().scale(10.0)},
    "floor": {"type": "rectangle", "bsdf": clay,
              "to_world": T().translate([0, 0.13, 0]) @ T().rotate([1, 0, 0], -90) @ T().scale(5.0)},
    "light": {"type": "point", "position": [2, 4, 3],
              "intensity": {"type": "rgb", "value": [45, 45, 45]}},
})
best = float("inf")
for _ in range(3):
    t0 = time.perf_counter()
    img = np.array(mi.render(scene, spp=spp), dtype=np.float32)[..., :3]
    best = min(best, time.perf_counter() - t0)
header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
with OpenEXR.File(header, {"RGB": np.ascontiguousarray(img)}) as f:
    f.write(out)
print(f"mitsuba3 scalar_rgb direct 512x512 {spp} spp: {best:.3f} s (best of 3)")
