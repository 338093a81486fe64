"""Mitsuba 3 `scalar_rgb` `path` on fuji's golden Cornell box (golden/cornell.toml), for the
final-gathering study in docs/accuracy-vs-speed.md.

    mitsuba_cornell.py REFERENCE.exr SPP [SPP ...]

Builds the same box (fuji's unit quad is Mitsuba's rectangle turned onto the xz-plane and
halved, its unit cube Mitsuba's cube halved, its level-4 smooth icosphere Mitsuba's sphere; a
transform is translate * Rz * Ry * Rx * scale, as fuji's), the ball light as a sphere emitter of
radiance I / (pi r^2) with a black BSDF (fuji's balls reflect nothing), a box pixel filter, and
paths of up to 26 vertices (fuji's reference: 24 scattering events). For each SPP it renders once
on the calling thread (run it under `taskset -c 1`), and prints the time and the RMSE and PSNR
against REFERENCE.exr (linear RGB, all channels, as `fuji compare` measures them).
"""
import sys, time
import numpy as np
import OpenEXR
import mitsuba as mi

mi.set_variant("scalar_rgb")
from mitsuba import ScalarTransform4f as T


def srt(scale=(1, 1, 1), rotate=(0, 0, 0), translate=(0, 0, 0)):
    if not isinstance(scale, (list, tuple)):
        scale = (scale, scale, scale)
    return (T().translate(list(translate)) @ T().rotate([0, 0, 1], rotate[2])
            @ T().rotate([0, 1, 0], rotate[1]) @ T().rotate([1, 0, 0], rotate[0])
            @ T().scale(list(scale)))


def diffuse(rgb):
    return {"type": "diffuse", "reflectance": {"type": "rgb", "value": rgb}}


white, red, green = diffuse([0.725, 0.71, 0.68]), diffuse([0.63, 0.065, 0.05]), diffuse([0.14, 0.45, 0.091])
# fuji's unit quad: [-0.5, 0.5]^2 in the xz-plane, facing +y.
quad = T().rotate([1, 0, 0], -90) @ T().scale(0.5)
intensity, radius = 25.0, 0.25


def load(path):
    with OpenEXR.File(path) as f:
        ch = f.channels()
        if "RGB" in ch:
            return np.array(ch["RGB"].pixels, dtype=np.float64)
        return np.stack([np.array(ch[c].pixels, dtype=np.float64) for c in "RGB"], -1)


def scene(spp):
    return mi.load_dict({
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 26, "hide_emitters": True},
        "sensor": {"type": "perspective", "fov": 39.3, "fov_axis": "y",
                   "to_world": T().look_at(origin=[2.78, 2.73, -8.0], target=[2.78, 2.73, 0.0], up=[0, 1, 0]),
                   "film": {"type": "hdrfilm", "width": 64, "height": 64, "rfilter": {"type": "box"},
                            "pixel_format": "rgb"},
                   "sampler": {"type": "independent", "sample_count": spp}},
        "floor": {"type": "rectangle", "bsdf": white,
                  "to_world": srt([5.528, 1, 5.592], translate=[2.764, 0, 2.796]) @ quad},
        "ceiling": {"type": "rectangle", "bsdf": white,
                    "to_world": srt([5.528, 1, 5.592], [180, 0, 0], [2.764, 5.488, 2.796]) @ quad},
        "back": {"type": "rectangle", "bsdf": white,
                 "to_world": srt([5.528, 1, 5.488], [-90, 0, 0], [2.764, 2.744, 5.592]) @ quad},
        "left": {"type": "rectangle", "bsdf": red,
                 "to_world": srt([5.488, 1, 5.592], [0, 0, 90], [5.528, 2.744, 2.796]) @ quad},
        "right": {"type": "rectangle", "bsdf": green,
                  "to_world": srt([5.488, 1, 5.592], [0, 0, -90], [0, 2.744, 2.796]) @ quad},
        "block": {"type": "cube", "bsdf": white,
                  "to_world": srt([1.66, 3.3, 1.66], [0, 17, 0], [3.685, 1.65, 3.5125]) @ T().scale(0.5)},
        "glass": {"type": "sphere", "center": [1.855, 0.851, 1.69], "radius": 0.85,
                  "bsdf": {"type": "dielectric", "int_ior": 1.5, "ext_ior": 1.0}},
        "light": {"type": "sphere", "center": [2.78, 5.2, 2.795], "radius": radius,
                  "bsdf": diffuse([0, 0, 0]),
                  "emitter": {"type": "area", "radiance": {"type": "rgb",
                              "value": [intensity / (np.pi * radius * radius)] * 3}}},
    })


reference = load(sys.argv[1])
print("| spp | seconds | rmse | psnr |")
print("| --- | --- | --- | --- |")
for spp in [int(s) for s in sys.argv[2:]]:
    s = scene(spp)
    t0 = time.perf_counter()
    img = np.array(mi.render(s, spp=spp), dtype=np.float64)[..., :3]
    seconds = time.perf_counter() - t0
    mse = float(np.mean((img - reference) ** 2))
    print(f"| {spp} | {seconds:.3f} | {np.sqrt(mse):.3e} | {10 * np.log10(1 / mse):.1f} |")
