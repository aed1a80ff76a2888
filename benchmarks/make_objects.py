"""Write the example objects of problems/objects/: a disc, a box and a mug.

    python benchmarks/make_objects.py

disc.toml: a 20 cm radius, 4 cm thick disc posed so that its mid-plane
cross-section grown by w/2 - delta = 2.5 cm is Table I row 1's circle.
box.toml: a 24 x 28 x 40 cm box.  mug.stl / mug.toml: a cylinder body with a
ring handle (not watertight as a whole: two meshes merged), grasped at the
handle's centre.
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
    for name in ("disc.toml", "box.toml", "mug.stl", "mug.toml"):
        print(f"wrote {ROOT / name}")


if __name__ == "__main__":
    main()
