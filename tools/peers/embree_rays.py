"""Two ray sets for a mesh, saved for `fuji rays`, and Embree 4's speed on the same rays.

    embree_rays.py MESH.obj PREFIX [--side S] [--chords N] [--seed K]

writes PREFIX.coherent.npy (an S x S pinhole view from in front of the mesh's box, the box
filling the view) and PREFIX.incoherent.npy (N chords from a sphere around the box to uniform
points inside it), float32 arrays of shape (n, 6): origin, unit direction, interval [0, inf).
Embree 4 (embreex, on the calling thread) traces both for closest hits and for occlusion; the
best of three runs of each is printed as Mrays/s, with the hit rate and the build time, and the
hit triangle per ray is saved as PREFIX.SET.embree.npy (-1 for a miss) to compare with fuji's.
"""
import argparse
import time

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh


def read_obj(path):
    """Vertices and triangles (fans of polygons) of a Wavefront OBJ, as fuji's loader reads it."""
    vertices, faces = [], []
    with open(path, encoding="utf-8", errors="replace") as text:
        for line in text:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                ids = [int(p.split("/")[0]) for p in parts[1:]]
                ids = [i - 1 if i > 0 else len(vertices) + i for i in ids]
                faces += [[ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1)]
    return np.asarray(vertices, np.float32), np.asarray(faces, np.int64)


def unit(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def ray_sets(vertices, side, chords, seed):
    lo, hi = vertices.min(0).astype(np.float64), vertices.max(0).astype(np.float64)
    centre, radius = (lo + hi) / 2, float(np.linalg.norm(hi - lo)) / 2
    # Coherent: a pinhole 2.5 radii in front of the box, a field of view the box fills.
    ys, xs = np.mgrid[0:side, 0:side]
    sx = (xs.ravel() + 0.5) / side * 2 - 1
    sy = 1 - (ys.ravel() + 0.5) / side * 2
    eye = centre + np.array([0.0, 0.0, 2.5 * radius])
    coherent_dir = unit(np.stack([sx * 0.4, sy * 0.4, -np.ones_like(sx)], 1))
    coherent = np.concatenate([np.broadcast_to(eye, coherent_dir.shape), coherent_dir], 1)
    # Incoherent: from a sphere of 1.5 radii to uniform points of the box.
    rng = np.random.default_rng(seed)
    start = centre + 1.5 * radius * unit(rng.normal(size=(chords, 3)))
    target = lo + rng.random((chords, 3)) * (hi - lo)
    incoherent = np.concatenate([start, unit(target - start)], 1)
    return {"coherent": coherent, "incoherent": incoherent}


def best_of(runs, f):
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh")
    ap.add_argument("prefix")
    ap.add_argument("--side", type=int, default=512)
    ap.add_argument("--chords", type=int, default=1 << 18)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    vertices, faces = read_obj(a.mesh)
    scene = rtcs.EmbreeScene()
    t0 = time.perf_counter()
    TriangleMesh(scene, vertices[faces])
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))
    build = time.perf_counter() - t0
    for name, rays in ray_sets(vertices, a.side, a.chords, a.seed).items():
        rays = np.ascontiguousarray(rays, np.float32)
        np.save(f"{a.prefix}.{name}.npy", rays)
        o, d = np.ascontiguousarray(rays[:, :3]), np.ascontiguousarray(rays[:, 3:])
        closest, ids = best_of(3, lambda: scene.run(o, d))
        occluded, _ = best_of(3, lambda: scene.run(o, d, query="OCCLUDED"))
        np.save(f"{a.prefix}.{name}.embree.npy", np.asarray(ids, np.int64))
        print(f"embree {name} rays={len(rays)} closest_mrays={len(rays) / closest / 1e6:.3f} "
              f"any_mrays={len(rays) / occluded / 1e6:.3f} hit_rate={np.mean(ids >= 0):.4f}")
    print(f"embree build_ms={build * 1e3:.1f} triangles={len(faces)}")


if __name__ == "__main__":
    main()
