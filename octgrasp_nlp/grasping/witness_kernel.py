"""The compiled loops behind :class:`certificates.Witnesses`: the chords a watch keeps, and which
of them new witnesses prove sinking.

A family's watched chords (hundreds) meet its witnesses as they come (a few at a time): as
numpy passes over the (chords, witnesses) products their overhead was most of the cost, and
every pair was measured although one witness suffices a chord.  This loop stops at the first
witness that proves a chord, skips the chords whose section is proved already, and computes
each pair's bound with the numpy passes' operations in their order (np.einsum sums three
products as ``(x + z) + y``), so it proves the same sections.  numba compiles it on first use
and caches it on disk.  The chords a watch keeps (those the floors leave unsure) are found in
one pass over the members' samples, with the same floats as the numpy passes it replaces.
"""

from __future__ import annotations

import numpy as np

from ..core.jit import compiled


@compiled
def prove_chords(
    points: np.ndarray,
    offsets: np.ndarray,
    start: np.ndarray,
    chord: np.ndarray,
    inverse: np.ndarray,
    radius: np.ndarray,
    owner: np.ndarray,
    proved: np.ndarray,
    margin: float,
) -> None:
    """Mark proved (in place) the sections of the chords some witness proves nearer to the
    surface than their radius: ``|q - p| + d(p) + margin < radius`` for the chord's point ``q``
    nearest to a witness ``p`` at distance ``d(p)``.

    Parameters
    ----------
    points : (w, 3) float
        The witnesses, cm.
    offsets : (w,) float
        Their distances to the surface, cm.
    start, chord : (c, 3) float
        The chords' starts and vectors, cm.
    inverse : (c,) float
        One over each chord's squared length, 1/cm^2 (0 for no length).
    radius : (c,) float
        Their sections' shrunk radii, cm.
    owner : (c,) int
        The flat index into ``proved`` of each chord's section.
    proved : (k s,) bool
        The sections proved sinking, flattened; updated in place.
    margin : float
        cm.
    """
    for c in range(len(start)):
        if proved[owner[c]]:
            continue  # proved already: another witness changes nothing
        sx, sy, sz = start[c, 0], start[c, 1], start[c, 2]
        cx, cy, cz = chord[c, 0], chord[c, 1], chord[c, 2]
        for w in range(len(points)):
            ax, ay, az = points[w, 0] - sx, points[w, 1] - sy, points[w, 2] - sz
            t = ((ax * cx + az * cz) + ay * cy) * inverse[c]
            if t < 0.0:
                t = 0.0
            elif t > 1.0:
                t = 1.0
            ox, oy, oz = ax - t * cx, ay - t * cy, az - t * cz
            gap = np.sqrt((ox * ox + oz * oz) + oy * oy) + offsets[w]
            if gap + margin < radius[c]:
                proved[owner[c]] = True
                break


@compiled
def unsure_chords(
    backbones: np.ndarray, floors: np.ndarray, shrunk: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The chords of members' sections that their samples' floors leave unsure
    (:func:`..objects.tube_kernel.open_plan`'s rule: ``(f_j + f_j+1 - L_j) / 2`` below the shrunk radius), in
    row-major order (member, section, chord).

    Parameters
    ----------
    backbones : (k, s, m, 3) float
        The members' sections' samples, cm.
    floors : (k, s, m) float
        Lower bounds on their distances to the surface, cm.
    shrunk : (k, s) float
        The sections' shrunk radii, cm.

    Returns
    -------
    owner : (c,) int
        Each chord's section, as the flat index ``member s + section``.
    start, chord : (c, 3) float
        Its start and its vector to its end, cm.
    inverse : (c,) float
        One over its squared length, 1/cm^2 (0 for no length).
    radius : (c,) float
        Its section's shrunk radius, cm.
    """
    k, s, m = floors.shape
    unsure = np.zeros((k, s, m - 1), dtype=np.bool_)
    count = 0
    for a in range(k):
        for b in range(s):
            for j in range(m - 1):
                dx = backbones[a, b, j + 1, 0] - backbones[a, b, j, 0]
                dy = backbones[a, b, j + 1, 1] - backbones[a, b, j, 1]
                dz = backbones[a, b, j + 1, 2] - backbones[a, b, j, 2]
                length = np.sqrt((dx * dx + dy * dy) + dz * dz)  # np.linalg.norm's order
                if (floors[a, b, j] + floors[a, b, j + 1] - length) / 2 < shrunk[a, b]:
                    unsure[a, b, j] = True
                    count += 1
    owner = np.empty(count, dtype=np.int64)
    start, chord = np.empty((count, 3)), np.empty((count, 3))
    inverse, radius = np.empty(count), np.empty(count)
    c = 0
    for a in range(k):
        for b in range(s):
            for j in range(m - 1):
                if not unsure[a, b, j]:
                    continue
                for i in range(3):
                    start[c, i] = backbones[a, b, j, i]
                    chord[c, i] = backbones[a, b, j + 1, i] - backbones[a, b, j, i]
                squared = (chord[c, 0] * chord[c, 0] + chord[c, 2] * chord[c, 2]) + chord[c, 1] * chord[c, 1]
                inverse[c] = 1.0 / squared if squared > 0 else 0.0
                owner[c], radius[c] = a * s + b, shrunk[a, b]
                c += 1
    return owner, start, chord, inverse, radius
