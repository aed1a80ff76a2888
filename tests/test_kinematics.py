import casadi as ca
import numpy as np
import pytest

from helpers import NOT_LIBM_TRIG, NUMPY_TRIG_IS_LIBM
from octgrasp_nlp.core.kinematics import (
    backbone_points,
    casadi_chain,
    chain,
    circle_from_section,
    frames_from_config,
    section_offset,
    sinc,
)
from octgrasp_nlp.core.representation import flip


def test_straight_section_goes_along_z():
    frames = frames_from_config(np.array([[0.0, 12.5, 0.7]]))
    np.testing.assert_allclose(frames.points[1], [0, 0, 12.5], atol=1e-14)
    np.testing.assert_allclose(frames.tangents[1], [0, 0, 1], atol=1e-14)


def test_quarter_circle_by_hand():
    # kappa = 0.1 (r = 10 cm), a quarter turn, plane turned by phi = pi/2:
    # the tip is 10 cm along -x of the turned frame (= -y of the base) and
    # 10 cm up, and the tangent there points along -y.
    frames = frames_from_config(np.array([[0.1, np.pi / 2 / 0.1, np.pi / 2]]))
    np.testing.assert_allclose(frames.points[1], [0, -10, 10], atol=1e-12)
    np.testing.assert_allclose(frames.tangents[1], [0, -1, 0], atol=1e-12)
    circle = circle_from_section(np.array([[0.1, 1.0, np.pi / 2]]), 0)
    np.testing.assert_allclose(circle.center, [0, -10, 0], atol=1e-12)
    assert circle.radius == pytest.approx(10.0)


def test_positions_continuous_through_zero_curvature():
    config = np.array([[0.0, 30.0, 0.3], [0.02, 20.0, 1.0]])
    base = frames_from_config(config).points
    for eps in (1e-4, 1e-7, 1e-10, -1e-10):
        perturbed = config.copy()
        perturbed[0, 0] = eps
        # Tip moves by about kappa s^2 / 2: linear, no blow-up near 0.
        assert np.max(np.abs(frames_from_config(perturbed).points - base)) < abs(eps) * 30.0**2 * 2


def test_casadi_derivatives_continuous_through_zero_curvature():
    x = ca.SX.sym("x", 6)
    points, _, _ = casadi_chain(x, 2)
    jac = ca.Function("dp2", [x], [ca.jacobian(points[2], x)])

    def at(kappa):
        return np.array(jac([kappa, 30.0, 0.3, 0.02, 20.0, 1.0]))

    zero = at(0.0)
    assert np.all(np.isfinite(zero))
    for kappa in (-1e-6, -1e-9, 1e-9, 1e-6):
        # Lipschitz in kappa, with the second derivative's scale (s^4 ~ 1e6 cm^4)
        assert np.max(np.abs(at(kappa) - zero)) < 1e6 * abs(kappa)
    # No jump where the series branch of sinc hands over (|k s| = 1e-3 for
    # section 1's full angle, |k s / 2| = 1e-3 for the half angle).
    for switch in (1e-3 / 30.0, 2e-3 / 30.0):
        below, above = at(switch * (1 - 1e-9)), at(switch * (1 + 1e-9))
        assert np.max(np.abs(above - below)) < 1e-6
    # d p_x / d kappa at kappa = 0 is -s^2/2 (cos phi) for section 1's tip.
    jac1 = ca.Function("dp1", [x], [ca.jacobian(points[1], x)])
    d = np.array(jac1([0.0, 30.0, 0.3, 0.0, 1.0, 0.0]))
    assert d[0, 0] == pytest.approx(-(30.0**2) / 2 * np.cos(0.3), rel=1e-9)


def test_flip_identity_keeps_the_shape():
    rng = np.random.default_rng(3)
    for _ in range(20):
        config = np.column_stack([rng.uniform(-0.05, 0.05, 3), rng.uniform(10, 50, 3), rng.uniform(-np.pi, np.pi, 3)])
        for i in range(3):
            np.testing.assert_allclose(backbone_points(flip(config, i)), backbone_points(config), atol=1e-9)


def test_numpy_and_casadi_agree():
    x = ca.SX.sym("x", 9)
    points, frames, tips = casadi_chain(x, 3)
    f = ca.Function("fk", [x], [ca.horzcat(*points), tips[3]])
    rng = np.random.default_rng(7)
    configs = np.stack(
        [
            np.column_stack([rng.uniform(-0.05, 0.05, 3), rng.uniform(10, 50, 3), rng.uniform(-np.pi, np.pi, 3)])
            for _ in range(25)
        ]
    )
    configs[0, 1, 0] = 0.0  # a straight middle section
    batch = frames_from_config(configs)  # vectorised over the 25
    for k, config in enumerate(configs):
        pts, tip = f(config.reshape(-1))
        np.testing.assert_allclose(np.array(pts).T, batch.points[k], atol=1e-10)
        np.testing.assert_allclose(np.array(tip), batch.tip_frames[k, 3], atol=1e-12)


def test_backbone_ends_at_section_tips():
    config = np.array([[0.02, 30.0, 0.5], [-0.03, 25.0, -1.0], [0.0, 10.0, 2.0]])
    pts = backbone_points(config, per_section=8)
    np.testing.assert_allclose(pts[:, -1], frames_from_config(config).points[1:], atol=1e-12)
    # arc length of samples: consecutive chords are shorter than s/8 but close
    chords = np.linalg.norm(np.diff(pts[0], axis=0), axis=-1)
    assert np.all(chords <= 30.0 / 8 + 1e-12) and np.all(chords > 30.0 / 8 * 0.99)


@pytest.mark.parametrize(
    "sections",
    [
        [((-0.03, 0.03), (20.0, 40.0)), ((-0.04, 0.04), (20.0, 45.0)), ((0.0, 0.05), (30.0, 60.0))],
        [((0.0, 0.03), (20.0, 40.0), (-1.0, 2.0)), ((-0.04, 0.01), (20.0, 45.0), (0.5, 3.0))],
    ],
    ids=["full-turn", "part-turn"],
)
def test_one_configurations_representation_is_the_batchs(sections):
    """in_bounds_representation of one configuration (scalar arithmetic)
    gives the bits of the same configuration in a batch (array arithmetic):
    flips, wrapped angles, and NaN where no reading fits."""
    from octgrasp_nlp.core.representation import in_bounds_representation
    from octgrasp_nlp.core.robot import Robot, Section

    robot = Robot(tuple(Section(*spec) for spec in sections))
    n = robot.n_sections
    rng = np.random.default_rng(7)
    configs = np.stack(
        [
            rng.uniform(-0.06, 0.06, (400, n)),
            rng.uniform(robot.lower[:, 1] - 2.0, robot.upper[:, 1] + 1.0, (400, n)),
            rng.uniform(-7.0, 7.0, (400, n)),
        ],
        axis=-1,
    )
    configs[::7, :, 0] = 0.0  # straight sections
    configs[::11, :, 2] = np.pi  # phi on the range's end
    configs[::13, 0, 2] = np.nan
    batch = in_bounds_representation(configs, robot)
    assert 20 <= np.isfinite(batch[:, 0, 0]).sum() < 390  # both kinds of answer are exercised
    for config, expected in zip(configs, batch):
        np.testing.assert_array_equal(in_bounds_representation(config[None], robot)[0], expected)
    # batches already in range as written (the shortcut of no flips): lengths out of range, and a
    # curvature a rounding below 0, which is still flipped
    inside = batch[np.isfinite(batch[:, 0, 0]) & np.all(batch[:, :, 0] >= 0, axis=1)]
    assert len(inside) >= 10
    for change in (None, (1, 1, robot.upper[1, 1] + 0.5), (0, 0, -1e-13)):
        probe = inside.copy()
        if change is not None:
            probe[::3, change[0], change[1]] = change[2]
        singles = np.array([in_bounds_representation(c[None], robot)[0] for c in probe])
        np.testing.assert_array_equal(in_bounds_representation(probe, robot), singles)


def _same_floats(a, b):
    """Equal to the bit but for NaN payloads: the same values, NaN where NaN, the same zero signs."""
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


@pytest.mark.skipif(not NUMPY_TRIG_IS_LIBM, reason=NOT_LIBM_TRIG)
def test_frames_are_chains_floats_to_the_bit_for_any_batch():
    """frames_from_config runs chain's recursion on the stacked batch: the same products in
    the same order, so the same floats (zero signs included) as chain on the components, for a
    single configuration, a batch and a nested batch alike, with straight sections, signed
    zeros and half turns among them."""
    rng = np.random.default_rng(4)
    for shape in [(3, 3), (2, 3), (1, 3, 3), (16, 3, 3), (4, 5, 3, 3), (0, 3, 3)]:
        for trial in range(12):
            config = rng.normal(size=shape) * rng.choice([0.0, 0.01, 1.0, 10.0], size=shape)
            if trial % 3 == 0:
                config[..., 2] = rng.choice([0.0, -0.0, np.pi, -np.pi / 2], size=shape[:-1])
            if trial % 4 == 0:
                config[..., 0] = rng.choice([0.0, -0.0], size=shape[:-1])
            n, batch = shape[-2], shape[:-2]
            points, sections, tips = chain(*([config[..., i, j] for i in range(n)] for j in range(3)))
            frames = frames_from_config(config)
            for got, parts in ((frames.points, points), (frames.section_frames, sections), (frames.tip_frames, tips)):
                flat = [np.broadcast_to(np.asarray(x, dtype=float), batch) for x in _components(parts)]
                expected = np.stack(flat, axis=-1).reshape(got.shape)
                assert _same_floats(got, expected), (shape, trial)


def _components(item):
    """The scalars or arrays of nested lists and tuples, in order."""
    if isinstance(item, (list, tuple)):
        return [x for part in item for x in _components(part)]
    return [item]


@pytest.mark.skipif(not NUMPY_TRIG_IS_LIBM, reason=NOT_LIBM_TRIG)
def test_backbone_points_are_the_einsums_floats_to_the_bit():
    """backbone_points writes out the rotation of the sections' local samples: the same
    floats, zero signs included, as the einsum it replaced (frames.points + einsum of the
    section frames and section_offset's samples), for any batch, sample count, straight
    sections and signed zeros."""
    rng = np.random.default_rng(7)
    for shape in [(3, 3), (1, 3, 3), (16, 3, 3), (2, 4, 2, 3), (5, 1, 3), (0, 3, 3)]:
        for per_section in (1, 8, 32):
            for trial in range(6):
                config = rng.normal(size=shape) * [0.05, 10.0, 2.0]
                config[..., 1] = np.abs(config[..., 1])
                if trial % 3 == 0:
                    config[..., 0] = rng.choice([0.0, -0.0], size=shape[:-1])
                if trial % 2 == 0:
                    config[..., 2] = rng.choice([0.0, -0.0, np.pi], size=shape[:-1])
                frames = frames_from_config(config)
                fractions = np.linspace(0.0, 1.0, per_section + 1)
                kappa, s = config[..., 0, None], config[..., 1, None]
                local = np.stack(np.broadcast_arrays(*section_offset(kappa, fractions * s)), axis=-1)
                turned = np.einsum("...nij,...nmj->...nmi", frames.section_frames, local)
                want = frames.points[..., :-1, None, :] + turned
                assert _same_floats(backbone_points(config, per_section), want), (shape, per_section, trial)


def test_frames_take_is_the_frames_of_those_configurations():
    """Frames.take of a batch's frames: the frames of the configurations taken, to the bit."""
    rng = np.random.default_rng(8)
    config = rng.normal(size=(40, 3, 3)) * [0.05, 10.0, 2.0]
    index = [7, 3, 3, 39, 0]
    taken, direct = frames_from_config(config).take(index), frames_from_config(config[index])
    for got, want in ((taken.points, direct.points), (taken.section_frames, direct.section_frames)):
        assert _same_floats(got, want)
    assert _same_floats(taken.tip_frames, direct.tip_frames)
    assert _same_floats(backbone_points(config[index], 32, taken), backbone_points(config[index], 32))


def test_numpy_sinc_is_numpys_to_the_bit():
    """kinematics.sinc of numpy values: np.sinc(x / pi)'s floats (zeros, signed zeros, tiny,
    huge, inf and NaN among them), for arrays and scalars."""
    rng = np.random.default_rng(9)
    x = np.concatenate([rng.normal(size=500) * 10.0 ** rng.integers(-12, 4, 500), [0.0, -0.0, 1e-300, np.inf, np.nan]])
    with np.errstate(invalid="ignore"):  # sin(inf), as np.sinc's
        assert _same_floats(sinc(x), np.sinc(x / np.pi))
        assert _same_floats(sinc(x.reshape(5, -1)), np.sinc(x.reshape(5, -1) / np.pi))
    for value in (0.0, -0.0, 0.3, -2.5):
        assert sinc(value) == np.sinc(value / np.pi) and type(sinc(value)) is type(np.sinc(value / np.pi))


def test_circles_compare_and_hash_by_value():
    """ObjectCircle == ObjectCircle raised "truth value of an array is ambiguous", and circles could
    not be keys (a user's trial, 2026-12-22): equal to the bit is equal, with one hash."""
    from octgrasp_nlp import ObjectCircle, load_problem

    a = ObjectCircle([1.0, 2.0, 3.0], [0.0, 0.0, 1.0], 5.0)
    b = ObjectCircle(np.array([1, 2, 3]), [-0.0, 0.0, 2.0], 5)  # the same circle, written otherwise
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != ObjectCircle([1.0, 2.0, 3.0], [0.0, 0.0, 1.0], 5.5) and a != "circle"
    row1 = load_problem("problems/table1-row1.toml")
    assert row1 == load_problem("problems/table1-row1.toml") and hash(row1) == hash(
        load_problem("problems/table1-row1.toml")
    )
