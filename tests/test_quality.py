"""Grasp quality: closed forms, the planar-arc threshold, invariances, degenerate sets."""

import json
import logging
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from octgrasp_nlp.grasping import wrenchspace
from octgrasp_nlp.grasping.quality import GraspQuality, capstan_ratio, even_indices, grasp_quality, quality_parts
from octgrasp_nlp.grasping.wrenches import (
    characteristic_length,
    friction_edges,
    primitive_wrenches,
    tangents_from_points,
)
from octgrasp_nlp.grasping.wrenchspace import epsilon_volume, load_margin

RADIUS = 22.5  # cm, Table I's object circles


def arc(degrees: float, radius: float = RADIUS, spacing: float = 1.0):
    """Contacts about every ``spacing`` cm on a planar arc centred on +x, both
    ends on it; outward normals radial; centre of mass at the circle's centre."""
    angle = math.radians(degrees)
    a = np.linspace(-angle / 2, angle / 2, max(2, int(round(radius * angle / spacing)) + 1))
    normals = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
    return radius * normals, normals, np.zeros(3)


def arc_threshold_deg(mu: float) -> float:
    """Wrap from which a planar arc is force-closed: the two end contacts'
    cones hold the chord between them when (pi - wrap) / 2 < atan(mu), and
    below that every contact force has a component along -x (the arc's
    middle), so no combination sums to zero.  The pyramid reaches the full
    cone along the arc, where its first edge points."""
    return 180.0 - 2.0 * math.degrees(math.atan(mu))


def quality_of(degrees: float, mu: float = 0.5, **options) -> GraspQuality:
    points, normals, centre = arc(degrees)
    return grasp_quality(points, normals, centre, mu, length=RADIUS, **options)


# -- friction cones and wrenches ------------------------------------------


def test_friction_edges_have_unit_normal_force_and_mu_tangential():
    normals = np.array([[0.0, 0.0, 1.0], [0.6, 0.8, 0.0]])
    edges = friction_edges(normals, 0.4, edges=8)
    assert edges.shape == (2, 8, 3)
    normal_part = np.einsum("mek,mk->me", edges, normals)
    np.testing.assert_allclose(normal_part, -1.0, atol=1e-15)  # pushing into the object
    tangential = edges + normals[:, None, :]
    np.testing.assert_allclose(np.linalg.norm(tangential, axis=2), 0.4, atol=1e-15)
    # Evenly spread: the edges average to the pure normal force.
    np.testing.assert_allclose(edges.mean(axis=1), -normals, atol=1e-15)
    # Consecutive edges 45 degrees apart.
    cosine = np.sum(tangential[:, 0] * tangential[:, 1], axis=1) / 0.4**2
    np.testing.assert_allclose(cosine, math.cos(math.pi / 4), atol=1e-14)


def test_first_edge_follows_the_given_tangent():
    normals = np.array([[1.0, 0.0, 0.0]])
    edges = friction_edges(normals, 0.5, tangents=np.array([[0.3, 0.0, 2.0]]))  # projected: +z
    np.testing.assert_allclose(edges[0, 0], [-1.0, 0.0, 0.5], atol=1e-15)


def test_tangents_run_along_the_sequence():
    points, normals, _ = arc(90.0)
    tangents = tangents_from_points(points, normals)
    a = np.arctan2(points[:, 1], points[:, 0])
    expected = np.stack([-np.sin(a), np.cos(a), np.zeros_like(a)], axis=1)  # d/da of the circle
    np.testing.assert_allclose(tangents, expected, atol=1e-12)


def test_tangent_falls_back_where_the_sequence_runs_along_the_normal():
    # Two contacts facing each other across x: the step between them is the normal.
    tangents = tangents_from_points([[5.0, 0, 0], [-5.0, 0, 0]], [[1.0, 0, 0], [-1.0, 0, 0]])
    np.testing.assert_allclose(np.abs(tangents), [[0, 0, 1.0], [0, 0, 1.0]], atol=1e-15)


def test_primitive_torques_about_the_centre_over_the_length():
    points = np.array([[1.0, 2.0, 3.0]])
    normals = np.array([[0.0, 0.0, 1.0]])
    centre = np.array([1.0, 0.0, 0.0])
    wrenches = primitive_wrenches(points, normals, centre, mu=0.0, length=4.0)
    assert wrenches.shape == (1, 8, 6)
    # Force (0, 0, -1) at lever (0, 2, 3): torque (-2, 0, 0), over 4 cm.
    np.testing.assert_allclose(wrenches[0, 3], [0, 0, -1, -0.5, 0, 0], atol=1e-15)


def test_characteristic_length_is_the_farthest_vertex():
    vertices = np.array([[1.0, 0, 0], [0, -3.0, 0], [0, 0, 2.0]])
    assert characteristic_length(vertices, [0.0, 0.0, 0.0]) == pytest.approx(3.0)
    assert characteristic_length(vertices, [0.0, 1.0, 0.0]) == pytest.approx(4.0)


# -- epsilon and volume against closed forms --------------------------------


def test_epsilon_and_volume_of_the_cross_polytope():
    # conv(+-e_i): facets sum |x_i| = 1 at distance 1/sqrt(6); volume 2^6 / 6!.
    wrenches = np.vstack([np.eye(6), -np.eye(6)])
    epsilon, volume = epsilon_volume(wrenches)
    # qhull's joggled input (QJ) moves the facets by ~1e-10 of the set's size
    assert epsilon == pytest.approx(1 / math.sqrt(6), rel=1e-9)
    assert volume == pytest.approx(64 / 720, rel=1e-9)


def test_epsilon_of_a_shifted_cube():
    corners = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T  # [-1, 1]^6, volume 64
    shift = np.array([0.3, -0.1, 0, 0, 0, 0])
    epsilon, volume = epsilon_volume(corners + shift)
    assert epsilon == pytest.approx(0.7, rel=1e-9)  # nearest facet x_1 = 1.3 (joggled: see above)
    assert volume == pytest.approx(64.0, rel=1e-9)
    assert epsilon_volume(corners + [1.2, 0, 0, 0, 0, 0]) == (0.0, pytest.approx(64.0))  # origin outside


def test_epsilon_ball_inside_the_arc_hull_by_support_function_and_lp():
    points, normals, centre = arc(160.0, spacing=5.0)  # 13 contacts, all hulled
    wrenches = primitive_wrenches(points, normals, centre, 0.5, RADIUS).reshape(-1, 6)
    epsilon, _ = epsilon_volume(wrenches)
    assert epsilon > 0.05
    # Ball inside: the support function h(d) = max_i w_i . d is >= epsilon in
    # every direction (sampled).
    rng = np.random.default_rng(7)
    directions = rng.normal(size=(20000, 6))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    support = np.max(directions @ wrenches.T, axis=1)
    assert support.min() >= epsilon * (1 - 1e-6)
    # ... and, independently of the hull, points of the ball are convex
    # combinations of the wrenches (LP feasibility).
    for d in directions[:40]:
        assert _in_hull(wrenches, epsilon * (1 - 1e-6) * d)
    # Tight: some direction reaches h(d) = epsilon, and just beyond the ball
    # along it lies outside the hull.
    facets = ConvexHull(wrenches).equations[:, :6]
    support_facets = np.max(facets @ wrenches.T, axis=1)
    nearest = facets[np.argmin(support_facets)]
    assert support_facets.min() == pytest.approx(epsilon, rel=1e-9)
    assert not _in_hull(wrenches, epsilon * (1 + 1e-4) * nearest)


def _in_hull(wrenches: np.ndarray, point: np.ndarray) -> bool:
    count = len(wrenches)
    a_eq = np.vstack([wrenches.T, np.ones(count)])
    result = linprog(np.zeros(count), A_eq=a_eq, b_eq=np.append(point, 1.0), bounds=(0, None), method="highs")
    return result.status == 0


# -- planar arcs -------------------------------------------------------------


def test_arc_over_pi_is_force_closed():
    result = quality_of(200.0, mu=0.5)
    assert result.force_closure
    assert result.epsilon > 0.15
    assert result.contact_points == 80


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0])
def test_arc_force_closure_starts_at_pi_minus_twice_the_friction_angle(mu):
    threshold = arc_threshold_deg(mu)
    assert not quality_of(threshold - 2.0, mu).force_closure
    assert quality_of(threshold + 2.0, mu).force_closure


def test_arc_under_pi_is_not_force_closed_below_the_friction_threshold():
    # 110 degrees < 126.9 (mu = 0.5), 150 < 157.4 (mu = 0.2): under pi, no closure.
    assert quality_of(110.0, 0.5).epsilon == 0.0
    assert quality_of(150.0, 0.2).epsilon == 0.0


def test_epsilon_grows_with_the_wrap():
    epsilons = [quality_of(degrees).epsilon for degrees in (130.0, 150.0, 180.0, 220.0, 270.0)]
    assert np.all(np.diff(epsilons) > 0), epsilons


def test_epsilon_grows_with_friction():
    epsilons = [quality_of(200.0, mu).epsilon for mu in (0.1, 0.3, 0.5, 0.8)]
    assert np.all(np.diff(epsilons) > 0), epsilons


@pytest.mark.parametrize("degrees", [90.0, 200.0, 360.0])
def test_no_friction_is_never_force_closed(degrees):
    # Radial normals through the centre of mass: no torque at all without friction.
    result = quality_of(degrees, mu=0.0)
    assert not result.force_closure
    assert (result.epsilon, result.volume) == (0.0, 0.0)


def test_reference_figures_of_the_arc():
    # A colleague's figures (22.5 cm circle, mu = 0.5): closed from about 127
    # degrees, epsilon 0.019 at 136, 0 at 110.  Here the threshold is
    # 180 - 2 atan(0.5) = 126.87 degrees exactly.
    assert not quality_of(126.5).force_closure
    assert quality_of(127.2).force_closure
    assert quality_of(136.0).epsilon == pytest.approx(0.019, abs=5e-4)
    assert quality_of(110.0).epsilon == 0.0


def test_subsampling_keeps_both_ends():
    indices = even_indices(80, 8)
    assert len(indices) == 8 and indices[0] == 0 and indices[-1] == 79
    assert np.all(np.diff(indices) > 0)
    np.testing.assert_array_equal(even_indices(5, 8), np.arange(5))


# -- pose ------------------------------------------------------------------


def test_metrics_do_not_depend_on_the_pose():
    # A helix on a cylinder: non-planar, force-closed, gravity off its axis.
    a = np.linspace(0.0, 2.2 * np.pi, 60)
    normals = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
    points = 8.0 * normals + np.outer(a, [0.0, 0.0, 1.2])
    centre = np.array([0.5, 0.0, 4.0])
    gravity = np.array([0.3, 0.0, -1.0])
    reference = grasp_quality(points, normals, centre, 0.5, gravity=gravity)
    assert reference.force_closure and reference.load_margin > 0
    for seed in (1, 2):
        rotation = Rotation.random(random_state=seed).as_matrix()
        shift = np.array([30.0, -12.0, 55.0]) * seed
        moved = grasp_quality(
            points @ rotation.T + shift,
            normals @ rotation.T,
            rotation @ centre + shift,
            0.5,
            gravity=rotation @ gravity,
        )
        assert moved.epsilon == pytest.approx(reference.epsilon, rel=1e-9)
        assert moved.volume == pytest.approx(reference.volume, rel=1e-9)
        assert moved.load_margin == pytest.approx(reference.load_margin, rel=1e-9)


# -- degenerate sets ---------------------------------------------------------


def test_one_contact_gives_zeros():
    result = grasp_quality([[5.0, 0, 0]], [[1.0, 0, 0]], [0, 0, 0], 0.5)
    assert (result.force_closure, result.epsilon, result.volume) == (False, 0.0, 0.0)
    assert result.contact_points == 1


def test_contacts_at_one_point_give_zeros():
    normals = Rotation.random(12, random_state=3).apply([1.0, 0.0, 0.0])
    result = grasp_quality(np.tile([5.0, 1.0, 0.0], (12, 1)), normals, [0, 0, 0], 0.8)
    assert (result.force_closure, result.epsilon, result.volume) == (False, 0.0, 0.0)


def test_no_contacts_gives_all_zeros():
    result = grasp_quality(np.zeros((0, 3)), np.zeros((0, 3)), [0, 0, 0], 0.5, wrap_angle=1.0)
    assert result.to_dict() == {
        "force_closure": False,
        "epsilon": 0.0,
        "volume": 0.0,
        "load_margin": 0.0,
        "capstan_ratio": 0.0,
        "contact_length_cm": 0.0,
        "contact_points": 0,
    }


def test_qhull_failure_falls_back_then_is_not_computed(monkeypatch, caplog):
    wrenches = np.vstack([np.eye(6), -np.eye(6)])
    real = wrenchspace.ConvexHull
    tried = []

    def joggle_fails(points, qhull_options):
        tried.append(qhull_options)
        if "QJ" in qhull_options:
            raise RuntimeError("QH6271 qhull topology error")
        return real(points, qhull_options=qhull_options)

    monkeypatch.setattr(wrenchspace, "ConvexHull", joggle_fails)
    assert epsilon_volume(wrenches)[0] == pytest.approx(1 / math.sqrt(6), rel=1e-6)  # exact merges
    assert tried == ["QJ", "Qx Q12"]

    def always_fails(points, qhull_options):
        raise RuntimeError("QH6154 qhull precision error")

    monkeypatch.setattr(wrenchspace, "ConvexHull", always_fails)
    # Not computed (null), not 0: 0 would read as "no force closure" for a cross-polytope whose epsilon is 0.41.
    with caplog.at_level(logging.WARNING, logger="octgrasp_nlp"):
        assert epsilon_volume(wrenches) == (None, None)
    (record,) = [r for r in caplog.records if r.name == "octgrasp_nlp"]
    assert record.levelno == logging.WARNING and "qhull failed on 12 wrenches" in record.getMessage()


# -- load margin -------------------------------------------------------------

SQUEEZE = (np.array([[5.0, 0, 0], [-5.0, 0, 0]]), np.array([[1.0, 0, 0], [-1.0, 0, 0]]), np.zeros(3))


@pytest.mark.parametrize("mu", [0.3, 0.5, 1.0])
def test_load_margin_of_a_squeeze_against_weight(mu):
    # Two contacts squeeze along x, the weight pulls along -z.  Balance: equal
    # normal forces n (x), equal friction f (z; the torques about y cancel
    # only so), 2 f = t.  Budget 2 n <= 1 and f <= mu_pyr n give t = mu_pyr:
    # mu with a pyramid edge along z, mu cos(pi/8) with a face there.
    points, normals, centre = SQUEEZE
    edge_up = np.array([[0.0, 0.0, 1.0]] * 2)
    assert load_margin(points, normals, centre, mu, tangents=edge_up) == pytest.approx(mu, rel=1e-9)
    face_up = np.array([[0.0, math.sin(math.pi / 8), math.cos(math.pi / 8)]] * 2)
    expected = mu * math.cos(math.pi / 8)
    assert load_margin(points, normals, centre, mu, tangents=face_up) == pytest.approx(expected, rel=1e-9)


def test_load_margin_of_a_squeeze_along_its_own_axis():
    # Load along +x: the contact at -5 pushes +x with the whole budget, t = 1.
    points, normals, centre = SQUEEZE
    assert load_margin(points, normals, centre, 0.5, gravity=(1.0, 0, 0)) == pytest.approx(1.0, rel=1e-9)


def test_load_margin_of_a_support_from_below():
    # A contact under the centre of mass pushes straight up: t = 1, friction or not.
    for mu in (0.0, 0.7):
        assert load_margin([[0, 0, -3.0]], [[0, 0, -1.0]], [0, 0, 0], mu) == pytest.approx(1.0, rel=1e-9)


def test_load_margin_is_zero_when_the_contacts_cannot_oppose_the_load():
    # Pressing down from above, within a cone that never points up (mu < inf).
    assert load_margin([[0, 0, 3.0]], [[0, 0, 1.0]], [0, 0, 0], 0.5) == 0.0
    # A frictionless squeeze has no vertical force.
    points, normals, centre = SQUEEZE
    assert load_margin(points, normals, centre, 0.0) == 0.0


def test_load_margin_of_an_arc_across_its_plane():
    # Weight across the arc's plane is held by friction alone: t <= mu (sum
    # of |f_z| <= mu sum n <= mu), reached once opposite contacts cancel their
    # normal forces (wrap >= 180: the ends at +-90 degrees balance the
    # torques too); below 180 the normal forces need friction in the plane.
    assert quality_of(200.0, 0.5).load_margin == pytest.approx(0.5, rel=1e-9)
    assert 0 < quality_of(150.0, 0.5).load_margin < 0.5
    points, normals, centre = arc(200.0)
    assert load_margin(points, normals, centre, 0.5) == pytest.approx(0.5, rel=1e-9)


def test_load_margin_solver_failure_is_zero_and_logged(monkeypatch, caplog):
    monkeypatch.setattr(wrenchspace, "_solve", lambda *args: (4, "numerical difficulties", None))
    points, normals, centre = SQUEEZE
    with caplog.at_level("WARNING", logger="octgrasp_nlp"):
        assert load_margin(points, normals, centre, 0.5) == 0.0
    assert "load margin LP failed" in caplog.text


@pytest.mark.parametrize("degrees, mu", [(200.0, 0.5), (150.0, 0.3), (90.0, 0.8), (300.0, 0.0)])
def test_margin_lp_is_linprogs_to_the_bit(degrees, mu, monkeypatch):
    # HiGHS called directly (wrenchspace._solve) is given what linprog(method="highs") gives
    # it: the whole solution, not only t, equals linprog's bit for bit, and so does t without
    # the direct call (the fallback for a scipy without its HiGHS module).
    points, normals, centre = arc(degrees)
    tilt = Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix()  # a generic load direction: no zero rows
    primitives = primitive_wrenches(points @ tilt.T, normals @ tilt.T, centre, mu, 1.0).reshape(-1, 6)
    load = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    count = len(primitives)
    t_max = float(np.max(np.linalg.norm(primitives, axis=1)))
    expected = linprog(
        np.append(np.zeros(count), -1.0),
        A_ub=np.append(np.ones(count), 0.0)[None, :],
        b_ub=[1.0],
        A_eq=np.hstack([primitives.T, load[:, None]]),
        b_eq=np.zeros(6),
        bounds=[(0.0, None)] * count + [(0.0, t_max)],
        method="highs",
    )
    status, _, x = wrenchspace._solve(primitives, load, t_max)
    assert status == expected.status == 0
    assert x.tobytes() == expected.x.tobytes()
    # the solver is shared: another program solved in between leaves no trace (passModel clears the basis)
    other = primitive_wrenches(*arc(120.0), 0.5, 1.0).reshape(-1, 6)
    wrenchspace._solve(other, load, float(np.max(np.linalg.norm(other, axis=1))))
    assert wrenchspace._solve(primitives, load, t_max)[2].tobytes() == x.tobytes()
    direct = wrenchspace.margin_lp(primitives, load)
    monkeypatch.setattr(wrenchspace, "_highs", None)
    assert wrenchspace.margin_lp(primitives, load) == direct
    # a scipy whose private HiGHS module has other names: linprog itself, the same answer
    monkeypatch.setattr(wrenchspace, "_highs", object())
    monkeypatch.setattr(wrenchspace, "_solver", lambda: object())
    assert wrenchspace._solve(primitives, load, t_max)[2].tobytes() == x.tobytes()


# -- capstan and the result type -----------------------------------------------


def test_capstan_ratio():
    assert capstan_ratio(0.5, math.pi) == pytest.approx(math.exp(math.pi / 2), rel=1e-15)
    assert capstan_ratio(0.0, 10.0) == 1.0
    assert quality_of(200.0, 0.3, wrap_angle=math.radians(200.0)).capstan_ratio == pytest.approx(
        math.exp(0.3 * math.radians(200.0))
    )


def test_result_to_dict_is_json_with_exactly_the_fields():
    result = quality_of(200.0, wrap_angle=3.5, contact_length_cm=78.5)
    data = result.to_dict()
    assert list(data) == [
        "force_closure",
        "epsilon",
        "volume",
        "load_margin",
        "capstan_ratio",
        "contact_length_cm",
        "contact_points",
    ]
    assert json.loads(json.dumps(data, allow_nan=False)) == data
    assert type(data["force_closure"]) is bool and type(data["contact_points"]) is int
    assert data["contact_length_cm"] == 78.5


def test_result_rejects_inconsistent_values():
    with pytest.raises(ValueError, match="force_closure"):
        GraspQuality(True, 0.0, 0.0, 0.0, 1.0, 0.0, 3)
    with pytest.raises(ValueError, match="epsilon"):
        GraspQuality(False, -0.1, 0.0, 0.0, 1.0, 0.0, 3)
    with pytest.raises(ValueError, match="volume"):
        GraspQuality(False, 0.0, float("nan"), 0.0, 1.0, 0.0, 3)
    with pytest.raises(ValueError, match="contact_points"):
        GraspQuality(False, 0.0, 0.0, 0.0, 1.0, 0.0, 2.5)  # type: ignore[arg-type]


# -- input validation ----------------------------------------------------------

GOOD = {"points": [[5.0, 0, 0], [0, 5.0, 0]], "normals": [[1.0, 0, 0], [0, 1.0, 0]], "centre": [0, 0, 0]}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"points": [[5.0, 0], [0, 5.0]]}, r"points must be an \(M, 3\) array"),
        ({"normals": [[1.0, 0, 0]]}, "one row per contact"),
        ({"points": [[np.nan, 0, 0], [0, 5.0, 0]]}, "points must be finite"),
        ({"normals": [[2.0, 0, 0], [0, 1.0, 0]]}, "unit vectors"),
        ({"centre": [0, 0]}, "centre must be a 3-vector"),
        ({"mu": -0.1}, "mu must be a finite number >= 0"),
        ({"mu": float("inf")}, "mu must be a finite number >= 0"),
        ({"length": 0.0}, "characteristic length"),
        ({"gravity": [0, 0, 0]}, "gravity must not be the zero vector"),
        ({"wrap_angle": -1.0}, "wrap angle"),
        ({"contact_length_cm": float("nan")}, "contact_length_cm"),
        ({"edges": 2}, "edges must be an integer >= 3"),
        ({"max_contacts": 1}, "max_contacts must be an integer >= 2"),
    ],
)
def test_grasp_quality_rejects_bad_input(change, message):
    with pytest.raises(ValueError, match=message):
        grasp_quality(**{**GOOD, **change})


def test_other_functions_reject_bad_input():
    with pytest.raises(ValueError, match="parallel to the normal"):
        friction_edges([[1.0, 0, 0]], 0.5, tangents=[[2.0, 0, 0]])
    with pytest.raises(ValueError, match="load must not be the zero wrench"):
        load_margin(GOOD["points"], GOOD["normals"], GOOD["centre"], 0.5, load=np.zeros(6))
    with pytest.raises(ValueError, match="every vertex is at the centre"):
        characteristic_length([[1.0, 2, 3]], [1.0, 2, 3])
    with pytest.raises(ValueError, match=r"wrenches must be an \(N, 6\) array"):
        epsilon_volume(np.zeros((10, 3)))
    with pytest.raises(ValueError, match="overflows"):
        capstan_ratio(1.0, 1000.0)


def test_quality_needs_only_numpy_and_scipy():
    # The quality modules import no FCL, trimesh or CasADi (the package namespace is lazy).
    code = (
        "import sys\n"
        "from octgrasp_nlp.grasping.quality import capstan_ratio\n"
        "assert not {'fcl', 'trimesh', 'casadi'} & set(sys.modules), sorted(sys.modules)\n"
        "print(capstan_ratio(0.5, 2.0))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert float(out) == pytest.approx(math.exp(1.0))


# -- the bounds the ranking relies on ----------------------------------------


def test_the_epsilon_bound_holds_and_a_proved_zero_is_zero():
    """On arcs of every wrap and random contact sets (helices, scattered
    points), epsilon from the hull is at most QualityParts' bound, and a set
    it proves not force-closed has epsilon 0; the parts complete to the
    same quality as grasp_quality."""
    rng = np.random.default_rng(4)
    cases = [arc(degrees) for degrees in range(60, 361, 20)]
    for _ in range(30):
        count = int(rng.integers(2, 40))
        t = np.sort(rng.uniform(0, rng.uniform(1, 9), count))
        points = np.stack([RADIUS * np.cos(t), RADIUS * np.sin(t), rng.uniform(0.5, 4) * t], axis=1)
        points += rng.normal(scale=rng.uniform(0, 3), size=points.shape)
        normals = points * [1, 1, 0] + rng.normal(scale=0.3, size=points.shape)
        cases.append((points, normals / np.linalg.norm(normals, axis=1, keepdims=True), rng.normal(size=3)))
    zeros, closed = 0, 0
    for points, normals, centre in cases:
        parts = quality_parts(points, normals, centre, 0.5)
        full = grasp_quality(points, normals, centre, 0.5)
        assert parts.complete() == full
        assert full.epsilon <= parts.epsilon_bound
        if parts.epsilon_is_zero:
            assert full.epsilon == 0.0
            zeros += 1
        closed += full.force_closure
    assert zeros >= 5 and closed >= 5  # both kinds among the cases


def test_the_load_margin_is_solved_on_first_use_and_kept(monkeypatch):
    """quality_parts leaves the margin LP to its first reader (the ranking needs it only where
    epsilons tie): none solved when the parts are made, one when read twice, and its value the
    one wrenchspace.load_margin gives from the points (torques unscaled)."""
    from octgrasp_nlp.grasping import quality

    solved = []
    real = quality.margin_lp
    monkeypatch.setattr(quality, "margin_lp", lambda *a: solved.append(1) or real(*a))
    points, normals, centre = arc(200.0)
    parts = quality.quality_parts(points, normals, centre, mu=0.5, length=22.5)
    assert solved == []
    first, again = parts.load_margin, parts.load_margin
    assert solved == [1] and first == again
    assert first == pytest.approx(load_margin(points, normals, centre, 0.5), rel=1e-9)
    assert parts.complete((0.1, 0.2)).load_margin == first and solved == [1]
