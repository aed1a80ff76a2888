"""Holding: the object's mass, the least squeeze, the arm's statics and limits, the payload.

Each figure is checked against an independent expectation: the closed form of a wrap with gravity
along the object's axis (W / mu), cvxpy's formulation of the same programs (dense statics, no
recursion, no closed form), a straight cantilever's moments, the pyramids that bound the cones'
epsilon, the volume of a box, and convergence from N to 2N samples.
"""

from __future__ import annotations

import itertools
import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp
import trimesh

from octgrasp_nlp import grasp
from octgrasp_nlp.cli import main
from octgrasp_nlp.core.errors import InputError
from octgrasp_nlp.core.robot import Robot, Section, octarm, robot_from_dict
from octgrasp_nlp.grasping.conewrench import cone_epsilon
from octgrasp_nlp.grasping.conic import triplets_csc
from octgrasp_nlp.grasping.contactset import statics_contacts
from octgrasp_nlp.grasping.holding import analyse, contact_forces, hold_bound
from octgrasp_nlp.grasping.rodstatics import arm_grid, arm_samples, internal_wrench, own_weight_wrench
from octgrasp_nlp.grasping.search import SearchTarget
from octgrasp_nlp.grasping.squeeze import least_squeeze, pyramids_excluded
from octgrasp_nlp.grasping.wrenches import primitive_wrenches
from octgrasp_nlp.grasping.wrenchspace import epsilon_volume, margin_lp
from octgrasp_nlp.objects.collision import ObjectModel
from octgrasp_nlp.objects.mass import GRAVITY_M_S2, object_mass

DOWN = np.array([0.0, 0.0, -1.0])


def _quiet_grasp(target, **settings):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return grasp(target, **settings)


@pytest.fixture(scope="module")
def tall_cylinder():
    """An upright cylinder 60 cm tall (radius 12 cm) and its grasps at mid-height: the wraps of
    its horizontal cut touch only its side, whose normals are horizontal."""
    mesh = trimesh.creation.cylinder(radius=12.0, height=60.0, sections=96)
    return _quiet_grasp(mesh, at=(30.0, 37.5, 60.0), planes=8, top=4, mass=2.0)


def test_a_wrap_of_over_half_a_turn_with_gravity_along_the_axis_needs_W_over_mu(tall_cylinder):
    """Horizontal normals can hold a vertical weight only by friction: sum N >= W / mu, and a
    wrap over pi balances the normal forces, so the least squeeze is exactly W / mu; it scales
    as 1 / mu for the same configuration."""
    result = tall_cylinder
    weight = 2.0 * GRAVITY_M_S2
    wraps = [g for g in result.grasps if g.wrap_angle >= math.pi]
    assert wraps, [g.wrap_angle for g in result.grasps]
    for g in wraps:
        assert g.to_dict()["quality"]["required_squeeze_N"] == pytest.approx(weight / 0.5, rel=0.01)
    config = wraps[0].config
    for mu in (0.3, 0.6, 0.9):
        forces = contact_forces(config, octarm(), result.object.mesh, mu, DOWN, weight)
        assert forces.required_squeeze_N == pytest.approx(weight / mu, rel=0.01)
        # the forces hold the weight: they sum to it, upwards, and lie in their cones
        assert np.sum(forces.forces, axis=0) == pytest.approx([0.0, 0.0, weight], abs=1e-5)
        normal = -np.sum(forces.forces * forces.normals, axis=1)
        tangential = np.linalg.norm(forces.forces + normal[:, None] * forces.normals, axis=1)
        assert np.all(normal >= -1e-7) and np.all(tangential <= mu * normal + 1e-6)
        assert normal.sum() == pytest.approx(forces.required_squeeze_N, rel=1e-6)


def test_ten_tonnes_are_infeasible_and_the_reason_says_why(tall_cylinder):
    result = _quiet_grasp(tall_cylinder.object, planes=8, top=4, mass=1e4)
    assert result.status == "infeasible"
    found = result.stats["grasps_found"]
    assert result.reason.startswith(f"none of the {found} penetration-free wraps holds the object's weight, 9.81e+04 N")
    assert "the best holds" in result.reason and "limited by the" in result.reason
    best = result.grasps[0].to_dict()["quality"]
    assert f"{best['safety_factor']:.3g} times it" in result.reason
    assert result.grasps and not any(g.holds for g in result.grasps)  # the wraps stay in the list
    assert [g.to_dict()["quality"]["holds"] for g in result.grasps] == [False] * len(result.grasps)


def test_mass_from_density_is_the_volume_in_cubic_metres_times_the_density():
    box = trimesh.creation.box(extents=(24.0, 28.0, 40.0))  # cm
    mass, notes = object_mass(box, density=700.0)
    assert mass.mass_kg == pytest.approx(700.0 * 24 * 28 * 40 * 1e-6) and notes == []
    assert mass.weight_N == pytest.approx(mass.mass_kg * 9.81) and mass.source == "density x mesh volume"
    assert object_mass(box)[0].mass_kg == pytest.approx(1000.0 * 24 * 28 * 40 * 1e-6)  # water by default
    assert object_mass(box, mass=3.0, file_density=5.0)[0].mass_kg == 3.0
    assert object_mass(box, density=2.0, file_mass=9.0)[0].mass_kg == pytest.approx(2.0 * 24 * 28 * 40 * 1e-6)
    opened = trimesh.Trimesh(box.vertices, box.faces[:-2])  # a face missing: not watertight
    hull, notes = object_mass(opened, "open box", density=1000.0)
    assert hull.source == "density x convex hull volume" and hull.mass_kg == pytest.approx(26.88)
    assert "open box is not watertight" in notes[0]
    with pytest.raises(InputError, match="mass or its density, not both"):
        object_mass(box, mass=1.0, density=1.0)


def test_the_grasp_answer_carries_the_mass_of_its_density():
    result = _quiet_grasp("problems/objects/box.toml", planes=1, top=1, density=500.0, max_solves=0)
    data = result.to_dict()
    assert data["mass_kg"] == pytest.approx(500.0 * 24 * 28 * 40 * 1e-6) and data["density_kg_m3"] == 500.0
    assert data["weight_N"] == pytest.approx(data["mass_kg"] * 9.81) and data["g_m_s2"] == 9.81
    assert data["limits"]["source"].startswith("assumed")


def _grasps_of(name: str, planes: int = 8, top: int = 4):
    result = _quiet_grasp(f"problems/objects/{name}.toml", planes=planes, top=top, mass=0.0)
    return result, SearchTarget.of(octarm(), ObjectModel(result.object.mesh))


@pytest.mark.parametrize("name", ["bottle", "mug"])
def test_the_required_squeeze_changes_by_under_one_percent_from_N_to_2N_samples(name):
    result, target = _grasps_of(name)
    checked = 0
    for g in result.grasps:
        figures = [
            analyse(g.config, octarm(), target.object_model, target.centre, 0.5, DOWN, per_section=n).squeeze_per_N
            for n in (16, 32, 64)
        ]
        if figures[0] is None:
            continue
        checked += 1
        assert abs(figures[1] / figures[0] - 1) < 0.01 and abs(figures[2] / figures[1] - 1) < 0.01, figures
    assert checked >= 1


def _skew(a):
    """(..., 3, 3): the matrices of a x . for vectors a (..., 3)."""
    out = np.zeros(a.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
    return out


def _cvxpy_payload(contacts, centre, mu, gravity):
    """The payload by cvxpy (Clarabel), from an independent formulation: every sample's
    internal wrench written directly as the sum of the loads beyond it and the arm's own
    weight beyond it (no recursion, no closed form before the first contact).  The k contact
    forces are one vector f (3k,); a sum of their moments about a point o is the constant
    matrix [skew(p_i - o) if i is beyond, else 0]_i times f, built in numpy (cvxpy compiles
    one matrix product a constraint much faster than a sum of thousands of scalar terms)."""
    cp = pytest.importorskip("cvxpy")
    arm, k = contacts.arm, contacts.count
    f = cp.Variable(3 * k)
    forces = cp.reshape(f, (k, 3), order="C")
    weight = cp.Variable()
    n = contacts.normals
    normal = -cp.sum(cp.multiply(forces, n), axis=1)
    rows = np.arange(k)
    moment_about = np.concatenate(_skew((contacts.points - centre) * 0.01), axis=1)  # (3, 3k)
    total = np.tile(np.eye(3), k)  # (3, 3k): the sum of the forces
    constraints = [total @ f + weight * gravity == 0, weight >= 0, moment_about @ f == 0]
    for i in range(k):
        constraints.append(cp.norm(forces[i] + normal[i] * n[i]) <= mu * normal[i])
    own = arm.points * 0.01
    for j in range(arm.count):
        beyond = (contacts.at >= j).astype(float)[rows]  # (k,) 1 for the contacts beyond sample j
        w = arm.weight_N[j:]
        n_own = w.sum() * gravity
        m_own = np.cross(own[j:] - own[j], np.outer(w, gravity)).sum(axis=0)
        t = arm.tangents[j]
        bending, twist, tension, compression = arm.limits[j]
        across = np.eye(3) - np.outer(t, t)
        if not beyond.any():  # the arm's own weight alone: constants within the limits
            assert np.linalg.norm(across @ m_own) <= bending and abs(t @ m_own) <= twist
            continue
        sums = total * np.repeat(beyond, 3)  # (3, 3k): the forces beyond j, summed
        levers = _skew((contacts.points - arm.points[j]) * 0.01) * beyond[:, None, None]
        n_j = n_own - sums @ f
        m_j = m_own - np.concatenate(levers, axis=1) @ f
        constraints += [cp.norm(across @ m_j) <= bending, cp.abs(t @ m_j) <= twist, t @ n_j <= tension]
        constraints.append(-(t @ n_j) <= compression)
    problem = cp.Problem(cp.Maximize(weight), constraints)
    problem.solve(solver="CLARABEL")
    return float(weight.value)


def _cross_rows(a, f):
    """a x f for a constant a and a cvxpy 3-vector f, as three expressions."""
    return [a[1] * f[2] - a[2] * f[1], a[2] * f[0] - a[0] * f[2], a[0] * f[1] - a[1] * f[0]]


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")
def test_the_squeeze_and_the_payload_agree_with_cvxpy():
    cp = pytest.importorskip("cvxpy")
    result, target = _grasps_of("mug", planes=16, top=3)
    robot, checked = octarm(), 0
    for g in result.grasps:
        hold = hold_bound(g.config, robot, target.object_model, target.centre, 0.5, DOWN).evaluated()
        samples = hold.samples
        if not hold.feasible:
            continue
        checked += 1
        # the least squeeze: min sum N over exact cones, balance of 1 N about the centre
        forces = cp.Variable((samples.count, 3))
        normal = -cp.sum(cp.multiply(forces, samples.normals), axis=1)
        lever = (samples.points - target.centre) * 0.01
        cones = [cp.norm(forces[i] + normal[i] * samples.normals[i]) <= 0.5 * normal[i] for i in range(samples.count)]
        torque = sum(cp.hstack(_cross_rows(lever[i], forces[i])) for i in range(samples.count))
        squeeze = cp.Problem(cp.Minimize(cp.sum(normal)), cones + [cp.sum(forces, axis=0) == -DOWN, torque == 0])
        squeeze.solve(solver="CLARABEL")
        ours = least_squeeze(samples, target.centre, 0.5, DOWN).per_newton
        assert ours == pytest.approx(squeeze.value, rel=1e-5)
        contacts = statics_contacts(g.config, robot, samples, 64)
        assert hold.payload_N == pytest.approx(_cvxpy_payload(contacts, target.centre, 0.5, DOWN), rel=1e-4)
    assert checked >= 1


def test_the_payload_is_within_its_first_step_bound():
    result, target = _grasps_of("bottle", planes=8, top=8)
    for g in result.grasps:
        bound = hold_bound(g.config, octarm(), target.object_model, target.centre, 0.5, DOWN)
        assert bound.evaluated().payload_N <= bound.bound_N + 1e-6


def test_a_payload_program_the_solver_cannot_answer_is_not_told_as_a_limit(monkeypatch):
    """Where Clarabel stops without an answer at every setting, the payload is 0 with the
    solver named as the reason (not a limit of the arm), and the grasp does not hold."""
    import octgrasp_nlp.grasping.conic as conic
    from octgrasp_nlp.grasping.payload import payload

    result, target = _grasps_of("bottle", planes=8, top=2)
    hold = hold_bound(result.grasps[0].config, octarm(), target.object_model, target.centre, 0.5, DOWN)
    contacts = statics_contacts(result.grasps[0].config, octarm(), hold.samples, 64)
    assert payload(contacts, target.centre, 0.5, DOWN).newtons > 0  # answered, normally
    real = conic.solve_standard

    def failing(a, b, cones, cost):
        answer = real(a, b, cones, cost)
        wanted = len(cost) > 3 * contacts.count  # the payload program (the squeeze has 3k variables)
        return replace(answer, status="failed", x=np.full(len(cost), np.nan)) if wanted else answer

    monkeypatch.setattr(conic, "solve_standard", failing)
    load = payload(contacts, target.centre, 0.5, DOWN)
    assert load.newtons == 0.0 and load.binding.limit == "solver"
    assert load.binding.words().startswith("its solver: Clarabel stopped without an answer")
    assert load.binding.to_dict()["section"] is None


def test_an_infeasible_squeezes_certificate_proves_the_pyramids_cannot_hold_either():
    """Where no squeeze in the exact cones holds the weight, the least squeeze's certificate
    proves the inscribed pyramids' load margin 0 (:func:`squeeze.pyramids_excluded`): checked
    against the margin LP itself on every contact set of a disc's grasps turned under five
    gravities and three frictions (some hold, some cannot), and a certificate that does not check proves nothing."""
    result, target = _grasps_of("disc", planes=8, top=4)
    gravities = [
        DOWN,
        np.array([0.0, 0.0, 1.0]),
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 0.6, -0.8]),
        np.array([0.0, -1.0, 0.0]),
    ]
    proved = held = 0
    for g in result.grasps:
        samples = hold_bound(g.config, octarm(), target.object_model, target.centre, 0.5, DOWN).samples
        for mu, gravity in itertools.product((0.5, 0.1, 0.02), gravities):
            pyramids = primitive_wrenches(samples.points, samples.normals, target.centre, mu, target.length)
            pyramids = pyramids.reshape(-1, 6)
            squeeze = least_squeeze(samples, target.centre, mu, gravity)
            margin = margin_lp(pyramids, np.concatenate([gravity, np.zeros(3)]))
            if squeeze.per_newton is not None:
                held += 1
                assert not pyramids_excluded(squeeze, pyramids, target.length, gravity)
                continue
            assert margin == 0.0  # the pyramids lie inside the cones
            if pyramids_excluded(squeeze, pyramids, target.length, gravity):
                proved += 1
            wrong = replace(squeeze, ray=-squeeze.ray)  # the opposite ray certifies nothing
            assert not pyramids_excluded(wrong, pyramids, target.length, gravity)
    assert proved >= 3 and held >= 3, (proved, held)


def test_the_hold_of_a_grasp_is_the_one_the_load_margin_decided_before():
    """Step 2 solves the least squeeze first and the pyramids' LP only where the certificate does
    not settle it: feasible exactly when the margin is positive or a squeeze holds (the rule of
    step 1 taking the margin), the same payload, and the margin LP left unsolved here."""
    result, target = _grasps_of("bottle", planes=8, top=6)
    for g in result.grasps:
        pyramids = g.parts.pyramids
        plain = hold_bound(g.config, octarm(), target.object_model, target.centre, 0.5, DOWN)
        lazy = replace(plain, pyramids=pyramids).evaluated()
        margin = margin_lp(pyramids, np.concatenate([DOWN, np.zeros(3)]))
        cones = least_squeeze(plain.samples, target.centre, 0.5, DOWN).per_newton is not None
        assert lazy.feasible == (margin > 0 or cones)
        told = replace(plain, feasible=True if margin > 0 else None).evaluated()
        assert (lazy.payload_N, lazy.binding) == (told.payload_N, told.binding)


def test_a_failed_cone_squeeze_where_the_pyramids_hold_takes_the_pyramids_squeeze(monkeypatch):
    """Where the pyramids' margin is positive the cones (which contain them) hold too: a cone
    solver that fails there gave a feasible hold without a squeeze, whose to_dict raised "not
    solved yet".  Its squeeze is now the pyramids', 1 / margin: never below the cones' own."""
    import octgrasp_nlp.grasping.holding as holding
    from octgrasp_nlp.grasping.squeeze import Squeeze

    result, target = _grasps_of("bottle", planes=8, top=3)
    plain = [hold_bound(g.config, octarm(), target.object_model, target.centre, 0.5, DOWN) for g in result.grasps]
    cones = [replace(h, pyramids=g.parts.pyramids).evaluated().squeezed() for h, g in zip(plain, result.grasps)]
    monkeypatch.setattr(holding, "least_squeeze", lambda *a: Squeeze(None, np.zeros((0, 3)), np.full(6, np.nan)))
    checked = 0
    for hold, good, g in zip(plain, cones, result.grasps):
        margin = margin_lp(g.parts.pyramids, np.concatenate([DOWN, np.zeros(3)]))
        failed = replace(hold, pyramids=g.parts.pyramids).evaluated().squeezed()
        assert failed.feasible == (margin > 0)
        if margin > 0:
            checked += 1
            assert failed.squeeze_per_N == pytest.approx(1 / margin)
            assert failed.squeeze_per_N >= good.squeeze_per_N * (1 - 1e-6)  # the pyramids ask more
            told = failed.to_dict(10.0, 2.0)  # it raised
            assert told["required_squeeze_N"] == pytest.approx(10.0 / margin)
    assert checked >= 2


def test_a_straight_cantilevers_moments():
    """A straight arm along z under sideways gravity (-x): its own weight's bending moment at a
    point s from the base is w (L - s)^2 / 2 (the lumped weights' trapezoid rule is exact for it)
    and its shear w (L - s), plus the half-stretch lumped at the sample itself (the cross-section
    takes the loads applied there); a tip load F along -x adds F (L - s); a twist comes from a
    load off the backbone."""
    lengths = (30.0, 30.0, 40.0)
    robot = Robot(tuple(Section(kappa=(-0.01, 0.01), length=(1.0, s), mass_per_length_kg_m=2.0) for s in lengths))
    config = np.array([[0.0, s, 0.0] for s in lengths])
    arm = arm_samples(config, robot, arm_grid(config, 50))
    gravity = np.array([-1.0, 0.0, 0.0])
    force, moment = own_weight_wrench(arm, gravity)
    total = 1.0  # m
    s = arm.sigma * 0.01
    w = 2.0 * 9.81  # N/m
    before = np.concatenate([[0.0], np.diff(s)])  # the stretch before each sample, m
    assert force[:, 0] == pytest.approx(-w * (total - s + before / 2), abs=1e-9)
    assert np.abs(moment[:, 1]) == pytest.approx(w * (total - s) ** 2 / 2, abs=1e-9)
    tip, load = arm.count - 1, np.array([[-5.0, 0.0, 0.0]])
    offset = arm.points[[tip]] + np.array([[0.0, 3.0, 0.0]])  # 3 cm off the axis, along y
    f2, m2 = internal_wrench(arm, np.array([tip]), offset, load, np.zeros(3))
    assert f2[:, 0] == pytest.approx(np.full(arm.count, -5.0))
    assert m2[:, 1] == pytest.approx(-5.0 * (total - s), abs=1e-9)  # (tip - r_j) x F about y
    assert m2[:, 2] == pytest.approx(np.full(arm.count, 5.0 * 0.03))  # the offset's twist about z


def test_the_cones_epsilon_lies_between_the_inscribed_and_circumscribed_pyramids():
    result, target = _grasps_of("bottle", planes=8, top=3)
    for g in result.grasps:
        hold = hold_bound(g.config, octarm(), target.object_model, target.centre, 0.5, DOWN)
        pick = np.round(np.linspace(0, hold.samples.count - 1, min(hold.samples.count, 10))).astype(int)
        points, normals = hold.samples.points[pick], hold.samples.normals[pick]
        ours = cone_epsilon(points, normals, target.centre, 0.5, target.length)
        inner = epsilon_volume(
            primitive_wrenches(points, normals, target.centre, 0.5, target.length, 16).reshape(-1, 6)
        )
        outer_mu = 0.5 / math.cos(math.pi / 16)
        outer = epsilon_volume(
            primitive_wrenches(points, normals, target.centre, outer_mu, target.length, 16).reshape(-1, 6)
        )
        assert inner[0] - 1e-7 <= ours <= outer[0] + 1e-7, (inner[0], ours, outer[0])


def test_weightless_is_the_geometric_answer():
    """mass 0: every penetration-free wrap holds, status ok, the ranking epsilon's (the holding
    part of the key ties), the squeeze 0 and the safety factor null."""
    result, _ = _grasps_of("mug", planes=16, top=3)
    assert result.status == "ok" and result.grasps
    quality = [g.to_dict()["quality"] for g in result.grasps]
    assert all(q["holds"] and q["required_squeeze_N"] in (0.0, None) and q["safety_factor"] is None for q in quality)
    epsilons = [q["epsilon"] for q in quality]
    assert epsilons == sorted(epsilons, reverse=True)


def test_the_answer_is_the_same_for_one_and_two_workers(tmp_path, capsys):
    outputs = []
    for workers in ("1", "2"):
        code = main(["grasp", "problems/objects/mug.toml", "--planes", "16", "--mass", "1", "--workers", workers,
                     "--json", "-", "--no-timing"])  # fmt: skip
        assert code == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1]
    data = json.loads(outputs[0])
    assert data["status"] == "ok" and data["mass_kg"] == 1.0 and data["grasps"][0]["quality"]["holds"]


def test_robot_files_give_limits_and_unlimited_sections_give_no_payload(tmp_path):
    table = {
        "sections": [
            {"kappa": [-0.0189, 0.0228], "length": [28.0, 42.0], "max_bending_Nm": 20.0, "mass_per_length_kg_m": 1.5},
            {"kappa": [-0.0327, 0.0379], "length": [26.5, 44.0]},
            {"kappa": [-0.045, 0.0808], "length": [32.5, 53.5], "max_twist_Nm": 2.0},
        ]
    }
    robot = robot_from_dict(table)
    assert robot.sections[0].max_bending_Nm == 20.0 and robot.sections[1].max_bending_Nm is None
    assert robot.limits_source == "the robot file"
    with pytest.raises(InputError, match="max_bending_Nm must be a positive number"):
        robot_from_dict({"sections": [{**table["sections"][0], "max_bending_Nm": -1.0}]})
    with pytest.raises(InputError, match="unknown keys: max_bend"):
        robot_from_dict({"sections": [{**table["sections"][1], "max_bend": 1.0}]})
    free = robot_from_dict({"sections": [{k: s[k] for k in ("kappa", "length")} for s in table["sections"]]})
    assert free.limits_source.startswith("none given")
    result = _quiet_grasp("problems/objects/mug.toml", robot=free, planes=16, top=3, mass=5.0)
    held = [g.to_dict()["quality"] for g in result.grasps if g.hold.feasible]
    assert held and all(q["payload_N"] is None and q["safety_factor"] is None and q["holds"] for q in held)


def test_the_command_line_refuses_mass_with_density_and_a_zero_safety(capsys):
    assert main(["grasp", "problems/objects/mug.toml", "--mass", "1", "--density", "2"]) == 2
    assert "not allowed with argument" in capsys.readouterr().err
    assert main(["grasp", "problems/objects/mug.toml", "--safety", "0"]) == 2
    assert "safety factor must be > 0" in capsys.readouterr().err
    assert main(["grasp", "problems/objects/mug.toml", "--mass", "-1"]) == 2
    assert "mass must be in [0, 1e+09]" in capsys.readouterr().err
    # the ranges of those that refuse 0 leave it out (they said [0, ...] of -1 and then refused 0)
    assert main(["grasp", "problems/objects/mug.toml", "--safety", "-1"]) == 2
    assert "safety factor must be in (0, 1e+06], got -1.0" in capsys.readouterr().err
    assert main(["grasp", "problems/objects/mug.toml", "--density", "-5"]) == 2
    assert "density must be in (0, 1e+09], got -5.0" in capsys.readouterr().err


def test_the_programs_matrices_are_scipys():
    """conic.triplets_csc builds what scipy's COO conversion builds: the same bits without
    repeated entries (the holding programs have none), the same sums to round-off with them."""
    rng = np.random.default_rng(7)
    for trial in range(200):
        m, n = (int(x) for x in rng.integers(1, 25, 2))
        if trial % 2:  # distinct entries, some of them explicit zeros
            flat = rng.choice(m * n, int(rng.integers(0, m * n + 1)), replace=False)
            rows, cols = flat % m, flat // m
        else:  # repeats
            k = int(rng.integers(0, 80))
            rows, cols = rng.integers(0, m, k), rng.integers(0, n, k)
        vals = rng.normal(size=len(rows)) * (rng.random(len(rows)) > 0.1)
        ours, theirs = triplets_csc(rows, cols, vals, (m, n)), sp.csc_matrix((vals, (rows, cols)), shape=(m, n))
        assert np.array_equal(ours.indptr, theirs.indptr) and np.array_equal(ours.indices, theirs.indices)
        if trial % 2:
            assert np.array_equal(ours.data, theirs.data)
        else:
            np.testing.assert_allclose(ours.data, theirs.data, rtol=0, atol=1e-12)


def test_shared_frames_give_the_check_and_the_hold_of_fresh_frames_to_the_bit():
    # the search computes a grasp's frames once for check_configuration and hold_bound:
    # each must return exactly what it returns computing them itself
    from octgrasp_nlp.core.kinematics import frames_from_config
    from octgrasp_nlp.core.models import GraspModel, check_configuration

    result, target = _grasps_of("bottle", planes=8, top=4)
    robot = octarm()
    assert result.grasps
    for g in result.grasps:
        frames = frames_from_config(np.asarray(g.config, dtype=float))
        model = GraspModel(g.model, robot.n_sections) if isinstance(g.model, int) else g.model
        assert check_configuration(g.config, robot, model, g.circle, frames) == check_configuration(
            g.config, robot, model, g.circle
        )
        shared = hold_bound(g.config, robot, target.object_model, target.centre, 0.5, DOWN, frames=frames)
        fresh = hold_bound(g.config, robot, target.object_model, target.centre, 0.5, DOWN)
        assert shared.bound_N == fresh.bound_N
        assert shared.samples.points.tobytes() == fresh.samples.points.tobytes()
        assert shared.samples.normals.tobytes() == fresh.samples.normals.tobytes()


def test_without_friction_a_contact_only_pushes():
    """mu = 0: the cones leave only normal forces, N >= 0.  Two contacts on either side of the
    centre hold a load along their normals with sum N = W (one pushes), and nothing holds a load
    across them; the search answers (it said "unbounded" and failed on writing the grasp)."""
    from octgrasp_nlp.grasping.contactset import ContactSamples

    points = np.array([[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0]])
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    samples = ContactSamples(np.array([0.0, 1.0]), points, normals, np.array([[0.0, 1.0, 0.0]] * 2))
    along = least_squeeze(samples, np.zeros(3), 0.0, np.array([1.0, 0.0, 0.0]))
    assert along.per_newton == pytest.approx(1.0, rel=1e-6)
    assert along.forces[0] == pytest.approx([-1.0, 0.0, 0.0], abs=1e-6) and np.allclose(along.forces[1], 0, atol=1e-6)
    assert least_squeeze(samples, np.zeros(3), 0.0, DOWN).per_newton is None
    mesh = trimesh.creation.cylinder(radius=12.0, height=40.0, sections=64)
    result = _quiet_grasp(mesh, at=(30.0, 37.5, 60.0), planes=8, mass=0.5, friction=0.0, gravity=(1.0, 0.0, 0.0))
    document = json.loads(result.to_json())
    assert document["grasps"]
    for g in document["grasps"]:  # pure normal forces: |sum f| = W <= sum |f| = sum N
        assert g["quality"]["required_squeeze_N"] >= document["weight_N"] * (1 - 1e-6)


def test_the_cones_epsilon_has_the_same_bits_on_one_blas_thread_and_on_two():
    """A Dask worker runs one BLAS thread, this process two: SLSQP's last digits followed them, and the
    box's grasp 3 was 0.000427133908 in-process and 0.0004271339083 in a Dask batch (a new user's,
    2026-12-22).  The minimisation now runs on one thread wherever it is called from."""
    from threadpoolctl import threadpool_limits

    result = _quiet_grasp("problems/objects/box.toml")
    hold = result.grasps[3].hold
    args = (hold.samples.points, hold.samples.normals, hold.centre, hold.mu, hold.length)
    with threadpool_limits(limits=2, user_api="blas"):
        two = cone_epsilon(*args)
    with threadpool_limits(limits=1, user_api="blas"):
        one = cone_epsilon(*args)
    assert two == one == hold.epsilon_cone == 0.0004271339083
