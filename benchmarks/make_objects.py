"""Write the example objects of problems/objects/: a disc, a box, a mug, a bottle and a duck.

    python benchmarks/make_objects.py      (the duck's union needs manifold3d: pip install manifold3d)

disc.toml: a 20 cm radius, 4 cm thick disc posed so that its mid-plane
cross-section grown by w/2 - delta = 2.5 cm is Table I row 1's circle.
box.toml: a 24 x 28 x 40 cm box.  mug.stl / mug.toml: a cylinder body with a
ring handle (not watertight as a whole: two meshes merged), grasped at the
handle's centre.  bottle.stl / bottle.toml: a 31 cm tall revolved bottle
(body radius 10.5 cm, neck 3 cm), posed at a tilt.  duck.stl / duck.toml: a
duck-like union of an ellipsoid body, a head and a beak, 34 cm long, turned.
The five are among the speed benchmark's 13 objects
(benchmarks/bench_grasp.py).
"""

from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1] / "problems" / "objects"


def main() -> None:
    ROOT.mkdir(parents=True, exist_ok=True)
    axis = np.array([-0.55, 0.0, 0.83]) / np.linalg.norm([-0.55, 0.0, 0.83])
    rotvec = Rotation.align_vectors([axis], [[0.0, 0.0, 1.0]])[0].as_rotvec()
    (ROOT / "disc.toml").write_text(
        "# A disc whose mid-plane cut, grown by w/2 - delta, is Table I row 1's circle.\n"
        '[object]\nshape = "cylinder"\nradius = 20.0\nheight = 4.0\ntranslation = [45.0, 37.5, 60.0]\n'
        f"rotation = [{', '.join(f'{v:.12f}' for v in rotvec)}]\n"
    )
    (ROOT / "box.toml").write_text(
        "# A box within the OctArm's reach.\n"
        '[object]\nshape = "box"\nextents = [24.0, 28.0, 40.0]\ntranslation = [45.0, 37.5, 60.0]\n'
        "rotation = [0.3, 0.0, 0.2]\n"
    )
    body = trimesh.creation.cylinder(radius=14.0, height=24.0, sections=64)
    handle = trimesh.creation.torus(major_radius=9.0, minor_radius=2.5, major_sections=48, minor_sections=16)
    handle.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # ring in the xz plane
    handle.apply_translation([20.5, 0.0, 0.0])
    mug = trimesh.util.concatenate([body, handle])
    mug.export(ROOT / "mug.stl")
    (ROOT / "mug.toml").write_text(
        "# A mug-like object (body + ring handle, two merged meshes), grasped at the handle's centre.\n"
        '[object]\nshape = "mesh"\nfile = "mug.stl"\ntranslation = [24.5, 37.5, 60.0]\nrotation = [0.0, 0.0, 0.0]\n'
        "grasp_point = [45.0, 37.5, 60.0]\n"
    )
    profile = [[0, 0], [10.0, 0], [10.5, 1.0], [10.5, 19.0], [9.5, 22.0], [6.0, 25.0], [3.0, 26.5], [3.0, 30.0],
               [3.4, 30.5], [3.4, 31.0], [0, 31.0]]  # fmt: skip
    bottle = trimesh.creation.revolve(np.array(profile, dtype=float), sections=64)
    bottle.apply_translation([0.0, 0.0, -15.5])
    bottle.export(ROOT / "bottle.stl")
    (ROOT / "bottle.toml").write_text(
        "# A 31 cm bottle (body radius 10.5 cm) standing tilted in the arm's workspace.\n"
        '[object]\nshape = "mesh"\nfile = "bottle.stl"\ntranslation = [40.0, 35.0, 65.0]\n'
        "rotation = [0.35, -0.2, 0.0]\n"
    )
    duck = _duck()
    duck.export(ROOT / "duck.stl")
    (ROOT / "duck.toml").write_text(
        "# A duck-like object, 34 cm long, turned in the arm's workspace.\n"
        '[object]\nshape = "mesh"\nfile = "duck.stl"\ntranslation = [42.0, 38.0, 62.0]\n'
        "rotation = [0.0, 0.25, 0.8]\n"
    )
    for name in ("disc.toml", "box.toml", "mug.stl", "mug.toml", "bottle.stl", "bottle.toml", "duck.stl", "duck.toml"):
        print(f"wrote {ROOT / name}")


def _duck() -> trimesh.Trimesh:
    """An ellipsoid body (30 x 20 x 16 cm), a head (radius 6.5 cm) and a beak, as one watertight mesh."""
    body = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    body.apply_scale([15.0, 10.0, 8.0])
    head = trimesh.creation.icosphere(subdivisions=3, radius=6.5)
    head.apply_translation([10.0, 0.0, 10.0])
    beak = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    beak.apply_scale([4.0, 2.5, 1.2])
    beak.apply_translation([17.0, 0.0, 9.5])
    return trimesh.boolean.union([body, head, beak], engine="manifold")


if __name__ == "__main__":
    main()
