"""The physics check (octgrasp_nlp.physics): the rod built from a configuration, the object's cylinder,
the closed form, and short PyElastica runs that assert real values: a light object held with its
weight carried by the contact, a heavy one dropped, and friction equal to mu times the squeeze while
it slips.

The runs need the [physics] extra (PyElastica, in the test extra too); the first one of a session
compiles PyElastica's numba kernels (50 s of CPU on the 2-core VM, measured with an empty
NUMBA_CACHE_DIR; cached on disk afterwards). Each run is about a second of simulated time at a 2e-4 s
step: 2-5 s.
"""

import json
import math
import re
import sys
from dataclasses import replace

import numpy as np
import pytest
import trimesh

from octgrasp_nlp import grasp, octarm
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.circle import ObjectCircle
from octgrasp_nlp.core.errors import InputError
from octgrasp_nlp.core.kinematics import backbone_points, frames_from_config
from octgrasp_nlp.physics.cylinder import ObjectCylinder, cylinder_from_grasp
from octgrasp_nlp.physics.prediction import closed_form
from octgrasp_nlp.physics.rod import M_PER_CM, rod_shape
from octgrasp_nlp.physics.settings import GRAVITY_M_S2, SimulationSettings
from octgrasp_nlp.physics.simulation import require_elastica, simulate_hold

CONFIG = np.array([[0.0137, 42.0, -1.78], [0.0235, 43.9, -0.40], [0.0690, 53.5, -1.36]])
#: short runs: 0.6 s of settling, 0.6 s with the weight (ramped over 0.1 s), a 2e-4 s step
SHORT = SimulationSettings(seconds=0.6, settle_s=0.6, load_ramp_s=0.1, time_step_s=2e-4)
CYLINDER_TOML = """[object]
shape = "cylinder"
radius = 12.0
height = 40.0
at = [30.0, 37.5, 60.0]
"""


def test_the_rod_follows_the_configuration_node_by_node():
    shape = rod_shape(CONFIG, element_cm=2.0)
    counts = np.bincount(shape.section)
    assert list(counts) == [int(round(s / 2.0)) for s in CONFIG[:, 1]]
    # section ends are nodes, where the kinematics put them
    ends = np.cumsum(counts)
    assert np.allclose(shape.positions_m[np.r_[0, ends]] / M_PER_CM, frames_from_config(CONFIG).points, atol=1e-9)
    # every node lies on the backbone (the kinematics sampled at the same arc lengths)
    for i, n in enumerate(counts):
        on = backbone_points(CONFIG, per_section=int(n))[i]
        start = 0 if i == 0 else ends[i - 1]
        assert np.allclose(shape.positions_m[start : start + n + 1] / M_PER_CM, on, atol=1e-9)
    chords = np.diff(shape.positions_m, axis=0)
    chords /= np.linalg.norm(chords, axis=1, keepdims=True)
    d = shape.directors
    assert np.allclose(d[:, 2], chords, atol=1e-12)  # d3 along each element
    assert np.allclose(np.einsum("nij,nkj->nik", d, d), np.eye(3), atol=1e-12)
    assert np.allclose(np.cross(d[:, 2], d[:, 0]), d[:, 1], atol=1e-12)  # right-handed, as PyElastica checks


def test_a_straight_section_is_exact():
    shape = rod_shape(np.array([[0.0, 30.0, 0.3], [1e-12, 20.0, 0.0]]), element_cm=5.0)
    assert np.all(np.isfinite(shape.positions_m)) and np.allclose(shape.positions_m[:, :2], 0.0, atol=1e-10)
    assert np.allclose(shape.positions_m[:, 2], np.linspace(0, 0.5, 11), atol=1e-12)


def test_a_cylinder_cut_across_its_axis_is_its_own_cylinder_and_a_box_is_approximated():
    robot = octarm()
    mesh = trimesh.creation.cylinder(radius=12.0, height=40.0, sections=96)
    mesh.apply_translation([30.0, 37.5, 60.0])
    circle = ObjectCircle([30.0, 37.5, 60.0], [0.0, 0.0, 1.0], 12.0 + 2.5)
    cyl = cylinder_from_grasp(circle, mesh.vertices, float(mesh.volume), robot)
    assert cyl.radius == pytest.approx(12.0) and cyl.length == pytest.approx(40.0)
    assert np.allclose(cyl.center, [30.0, 37.5, 60.0]) and "is this cylinder" in cyl.note
    box = trimesh.creation.box(extents=[20.0, 20.0, 40.0])
    boxed = cylinder_from_grasp(ObjectCircle([0, 0, 5.0], [0, 0, 1.0], 10 * math.sqrt(2) + 2.5), box.vertices,
                                float(box.volume), robot)  # fmt: skip
    assert boxed.length == pytest.approx(40.0) and boxed.center[2] == pytest.approx(0.0)
    assert boxed.note.startswith("approximated") and "64%" in boxed.note  # 20 x 20 of pi 14.14^2
    # a simulation of the box's stand-in tests the cylinder, not the box: the verdict line says so
    assert (cyl.stands_in, boxed.stands_in) == (False, True) and cyl.to_dict()["stands_in"] is False


def test_the_closed_form_applies_to_half_wraps_and_more_with_gravity_along_the_axis():
    axis = np.array([0.0, 0.0, 1.0])
    assert closed_form(9.81, 0.5, math.pi, -axis, axis).least_squeeze_N == pytest.approx(19.62)
    assert closed_form(9.81, 0.25, 4.0, axis, axis).least_squeeze_N == pytest.approx(39.24)  # 1/mu, either sense
    assert closed_form(9.81, 0.5, 3.0, -axis, axis).least_squeeze_N is None
    tilted = closed_form(9.81, 0.5, 4.0, np.array([0.0, 0.5, -1.0]), axis)
    assert tilted.least_squeeze_N is None and "26.6 degrees" in tilted.source
    assert closed_form(9.81, 0.5, 4.0, -axis, axis).holds(19.0) is False


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"mass_kg": -1.0, "squeeze_N": 10.0}, "non-negative"),
        ({"mass_kg": 1.0}, "one of squeeze_N"),
        ({"mass_kg": 1.0, "squeeze_N": 10.0, "tighten": 0.1}, "one of squeeze_N"),
        ({"mass_kg": 1.0, "squeeze_N": -5.0}, "positive"),
        ({"mass_kg": 1.0, "squeeze_N": 10.0, "gravity": (0, 0, 0)}, "non-zero"),
        ({"mass_kg": 1.0, "squeeze_N": 10.0, "sections": ()}, "no section"),
    ],
)
def test_bad_simulation_input_is_refused_before_any_simulation(kwargs, message):
    cyl = ObjectCylinder([30.0, 37.5, 60.0], [0, 0, 1.0], 12.0, 40.0)
    kwargs = {"gravity": (0, 0, -1.0), "friction": 0.5, **kwargs}
    with pytest.raises(InputError, match=message):
        simulate_hold(CONFIG, cyl, **kwargs)


def test_without_pyelastica_the_error_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "elastica", None)  # import elastica now raises ImportError
    said = r"pip install 'pyelastica>=1.0' \(the \[physics\] extra: pip install -e '\.\[physics\]' in a checkout\)"
    with pytest.raises(InputError, match=said):
        require_elastica()


@pytest.fixture(scope="module")
def cylinder_grasps(tmp_path_factory):
    """The grasps of a 12 cm cylinder standing in the arm's workspace (a 211-degree Model-1 wrap)."""
    pytest.importorskip("elastica", reason="the physics check needs the [physics] extra")
    path = tmp_path_factory.mktemp("physics") / "cylinder.toml"
    path.write_text(CYLINDER_TOML)
    result = grasp(path, planes=8, top=2, mass=0.0)  # weightless: each simulation gives its own mass
    assert result.status == "ok" and result.grasps[0].wrap_angle > math.pi
    return path, result


def test_a_light_object_stays_with_its_weight_on_the_contact(cylinder_grasps):
    _, result = cylinder_grasps
    mass = 0.3 * 0.5 * 20.0 / GRAVITY_M_S2  # 30 % of what mu x 20 N holds
    check = result.simulate(0, mass_kg=mass, friction=0.5, squeeze_N=20.0, settings=SHORT)
    sim = check.simulation
    assert sim.stays and sim.slip_cm < 0.1
    assert sim.settled_squeeze_N == pytest.approx(20.0, rel=0.05)  # the target squeeze, reached
    assert sim.support_N == pytest.approx(sim.weight_N, rel=0.05)  # the contact carries the weight
    # the hold analysis's least squeeze, W / mu for a wrap of over 180 degrees, gravity along the axis
    assert check.prediction.least_squeeze_N == pytest.approx(sim.weight_N / 0.5, rel=0.01)
    assert check.closed_form.least_squeeze_N == pytest.approx(sim.weight_N / 0.5)
    assert check.prediction.source.startswith("hold analysis") and check.analysis["payload_N"] > 0
    assert check.predicted_holds and check.agrees
    assert sim.sections == (2,) and "is this cylinder" in check.cylinder.note
    lines = check.table().splitlines()
    assert f"closed form W / mu: {sim.weight_N / 0.5:.3g} N" in lines
    # where no closed form applies (a wrap under 180 degrees), the line says why (docs/physics.md)
    axis = np.array([0.0, 0.0, 1.0])
    under = replace(check, closed_form=closed_form(sim.weight_N, 0.5, 3.0, -axis, axis))
    assert "no closed form: the wrap is 172 degrees, under 180" in under.table().splitlines()


def test_a_heavy_object_drops_and_slides_with_friction_mu_times_the_squeeze(cylinder_grasps):
    _, result = cylinder_grasps
    mass = 3.0 * 0.5 * 20.0 / GRAVITY_M_S2  # three times what mu x 20 N holds
    check = result.simulate(0, mass_kg=mass, friction=0.5, squeeze_N=20.0, settings=SHORT)
    sim = check.simulation
    assert not sim.stays and sim.slip_cm > 5.0 and sim.seconds < SHORT.seconds  # stopped once it dropped
    assert check.predicted_holds is False and check.agrees
    history = {k: np.asarray(v) for k, v in sim.history.items()}
    fast = np.gradient(history["slip_cm"], history["t_s"]) > 5.0  # sliding at over 5 cm/s
    assert fast.sum() >= 3
    ratio = history["support_N"][fast] / (0.5 * history["squeeze_N"][fast])
    assert np.allclose(ratio, 1.0, atol=0.02)  # Coulomb: the friction along the axis is mu N


def test_another_friction_solves_the_hold_analysis_again_and_scales_as_one_over_mu(cylinder_grasps):
    _, result = cylinder_grasps
    settings = SimulationSettings(seconds=0.1, settle_s=0.2, time_step_s=2e-4)
    checks = [result.simulate(0, mass_kg=1.0, friction=mu, squeeze_N=30.0, settings=settings) for mu in (0.4, 0.8)]
    assert all("solved again" in c.prediction.source for c in checks)  # the search's mu was 0.5
    weight = checks[0].simulation.weight_N
    assert checks[0].prediction.least_squeeze_N == pytest.approx(weight / 0.4, rel=0.02)
    assert checks[1].prediction.least_squeeze_N == pytest.approx(weight / 0.8, rel=0.02)


def test_an_actuation_beyond_the_arm_is_said(cylinder_grasps):
    _, result = cylinder_grasps
    settings = SimulationSettings(seconds=0.05, settle_s=0.1, time_step_s=2e-4)
    kappa = abs(result.grasps[0].config[2, 0])
    notes = result.simulate(0, mass_kg=0.0, tighten=0.2, settings=settings).notes
    # 20 % tighter: |kappa3| 1.2 x 0.0690 = 0.0828 > 0.0808 1/cm; EI 20 N m^2 x 0.2 kappa3 = 27.6 > 7.8 N m
    assert any(f"rest curvature {1.2 * kappa:.4f} 1/cm lies beyond its range" in n for n in notes), notes
    moment = 20.0 * 0.2 * kappa * 100
    assert any(f"actuation moment {moment:.3g} N m exceeds its bending limit 7.8 N m" in n for n in notes), notes
    assert not result.simulate(0, mass_kg=0.0, tighten=0.01, settings=settings).notes


def test_the_squeeze_grows_with_the_actuation(cylinder_grasps):
    _, result = cylinder_grasps
    settings = SimulationSettings(seconds=0.1, settle_s=0.4, load_ramp_s=0.0, time_step_s=2e-4)
    low, high = (result.simulate(0, mass_kg=0.0, tighten=t, settings=settings).simulation for t in (0.005, 0.01))
    assert 10.0 < low.settled_squeeze_N < high.settled_squeeze_N
    assert high.settled_squeeze_N / low.settled_squeeze_N == pytest.approx(2.0, rel=0.2)  # about linear
    assert low.stays and high.stays  # weightless: nothing to drop


def test_simulate_on_the_command_line_from_a_grasp_file(cylinder_grasps, tmp_path, capsys):
    path, result = cylinder_grasps
    grasps = tmp_path / "grasps.json"
    grasps.write_text(result.to_json())
    args = ["simulate", str(path), "--grasps", str(grasps), "--index", "1", "--mass", "0.5", "--squeeze", "30",
            "--seconds", "0.3", "--time-step", "2e-4", "--json", "-", "--no-timing"]  # fmt: skip
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["grasp"].startswith("grasp 1 of") and out["simulation"]["stays"] is True
    assert out["simulation"]["mass_kg"] == 0.5 and "wall_seconds" not in out["simulation"]
    assert out["config"] == [[float(v) for v in row] for row in result.grasps[1].config]
    assert main(args[:4] + ["--index", "7", "--mass", "0.5"]) == 2
    assert "out of range" in capsys.readouterr().err


def test_a_grasp_files_hold_analysis_is_judged_at_the_weight_simulated(tmp_path, capsys):
    """A new user's find (2026-12-22): ``--grasps`` of a 0.5 kg search simulated at 5 kg printed the
    file's safety factor and verdict (3.48, holds) for the 49 N weight.  Now they are those of the
    search's own hold analysis at that weight: the squeeze scales with it, the payload does not."""
    pytest.importorskip("elastica", reason="the physics check needs the [physics] extra")
    path = tmp_path / "cylinder.toml"
    path.write_text(CYLINDER_TOML)
    result = grasp(path, planes=8, top=1, mass=0.5)
    grasps = tmp_path / "grasps.json"
    grasps.write_text(result.to_json())
    args = ["simulate", str(path), "--grasps", str(grasps), "--mass", "5", "--seconds", "0.3", "--time-step", "2e-4",
            "--json", "-", "--no-timing"]  # fmt: skip
    assert main(args) == 0
    said = json.loads(capsys.readouterr().out)["hold_analysis"]
    weight = 5 * GRAVITY_M_S2
    expected = result.grasps[0].hold.to_dict(weight, result.safety)
    assert said["weight_N"] == pytest.approx(weight)
    assert said["payload_N"] == pytest.approx(expected["payload_N"])
    assert said["required_squeeze_N"] == pytest.approx(expected["required_squeeze_N"])
    assert said["safety_factor"] == pytest.approx(expected["safety_factor"])
    assert said["holds"] is expected["holds"] is False  # 0.5 kg held with safety 2 is not 5 kg


def test_an_object_without_a_grasp_is_an_infeasible_answer_not_an_error(tmp_path, capsys):
    """A valid object the arm cannot grasp (out of reach) has nothing to simulate: exit 0, the
    search's reason, and a JSON whose status says so."""
    pytest.importorskip("elastica", reason="the physics check needs the [physics] extra")
    path = tmp_path / "cylinder.toml"
    path.write_text(CYLINDER_TOML.replace("at = [30.0, 37.5, 60.0]", "at = [500.0, 0.0, 0.0]"))
    assert main(["simulate", str(path), "--planes", "4"]) == 0
    said = capsys.readouterr()
    assert said.out.startswith("cylinder: infeasible: no grasp to simulate: every cut's circle is out of reach")
    assert said.out.count("\n") == 1
    assert main(["simulate", str(path), "--planes", "4", "--json", "-"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "infeasible" and "out of reach" in out["reason"] and "simulation" not in out


@pytest.mark.parametrize(
    "change",
    [
        ("at = [30.0, 37.5, 60.0]", "at = [31.0, 37.5, 60.0]"),  # moved 1 cm sideways
        ("radius = 12.0", "radius = 11.0"),  # another cylinder
    ],
)
def test_a_grasp_file_of_another_object_or_pose_is_refused(cylinder_grasps, tmp_path, capsys, change):
    """A new user's slip (2026-12-21): a grasp JSON of one object simulated on another gave a
    verdict. The sections' depths in the object given must be those the file records."""
    _, result = cylinder_grasps
    grasps = tmp_path / "grasps.json"
    grasps.write_text(result.to_json())
    other = tmp_path / "other.toml"
    other.write_text(CYLINDER_TOML.replace(*change))
    assert main(["simulate", str(other), "--grasps", str(grasps), "--mass", "0.5", "--seconds", "0.3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "grasp 0 is not a grasp of other as posed here" in err and "(cylinder)" in err


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--seconds", "-1"], "seconds must be positive"),
        (["--time-step", "0"], "time_step_s must be positive"),
        (["--time-step", "0.5"], r"time_step_s must be at most 0.001 s, got 0.5"),  # it simulated "20 s"
        (["--time-step", "0.001", "--seconds", "0.05"], "fewer than 100 steps in the hold of 0.05 s"),
        (["--stiffness", "inf"], "not a finite number"),
        (["--stiffness", "-20"], "bending_stiffness_Nm2 must be positive"),
        (["--tighten", "-0.1"], r"tighten must be a fraction in \[0, 10\]"),
        (["--squeeze", "0"], "squeeze must be a positive number"),
        (["--squeeze", "5", "--tighten", "0.1"], "not allowed with"),
        (["--tighten", "0.02", "--hold-squeeze"], "holds a target squeeze"),
        (["--grasps", "no-such.json"], "no such file"),
    ],
)
def test_bad_simulate_options_exit_2_with_one_line(extra, message, tmp_path, capsys):
    path = tmp_path / "cylinder.toml"
    path.write_text(CYLINDER_TOML)
    assert main(["simulate", str(path), "--planes", "4", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and re.search(message, err), err


def test_the_creep_speed_solves_the_regularised_friction_balance():
    from octgrasp_nlp.physics.settings import creep_speed_m_s

    c, mu = 2500.0, 0.5
    # an even share: W / (2 c n)
    assert creep_speed_m_s(np.full(5, 8.0), mu, 10.0, c) == pytest.approx(10.0 / (2 * c * 5))
    # two elements carry the squeeze, three press lightly: the light ones saturate at mu F and the speed is
    # the root of sum min(2 c v, mu F_i) = W, found here by bisection
    forces, weight = np.array([18.0, 1.0, 1.5, 0.5, 17.0]), 17.0
    low, high = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if np.minimum(2 * c * mid, mu * forces).sum() < weight else (low, mid)
    speed = creep_speed_m_s(forces, mu, weight, c)
    assert speed == pytest.approx(low, rel=1e-9)
    assert speed > 1.8 * weight / (2 * c * 5)  # about twice the even share's
    assert math.isinf(creep_speed_m_s(forces, mu, mu * forces.sum(), c))  # friction cannot hold it


def test_the_contact_overlap_is_pyelasticas_segment_from_the_midpoint():
    """Against PyElastica's own segment distance: each element's contact segment runs from its midpoint one
    element length on, so the tip's reaches beyond the rod's end (where a curled tip presses hardest)."""
    pytest.importorskip("elastica", reason="the physics check needs the [physics] extra")
    from elastica.contact_utils import _find_min_dist  # PyElastica's, as its rod-cylinder contact calls it

    from octgrasp_nlp.physics.simulation import contact_overlaps_m

    rng = np.random.default_rng(3)
    angles = np.linspace(0.0, 3.6, 13)
    nodes = np.stack([0.16 * np.cos(angles), 0.16 * np.sin(angles), 0.01 * angles], axis=1)
    nodes += rng.normal(0, 3e-3, (13, 3))
    axis, centre, reach, length = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.02]), 0.163, 0.4
    overlaps = contact_overlaps_m(nodes, centre, axis, reach, length / 2)
    bottom = centre - axis * length / 2
    expected = []
    for i in range(12):
        start, edge = 0.5 * (nodes[i] + nodes[i + 1]), nodes[i + 1] - nodes[i]
        gap, _, _ = _find_min_dist(start, edge, bottom, axis * length)
        expected.append(max(reach - np.linalg.norm(gap), 0.0))
    assert np.count_nonzero(expected) >= 4
    assert np.allclose(overlaps, expected, atol=1e-12)


def test_a_held_squeeze_stays_the_target_under_the_load(cylinder_grasps):
    """hold_squeeze corrects the actuation while the weight is on (force control), so the squeeze the weight
    is judged against stays the target; the fixed actuation keeps the rest curvature reached before it."""
    _, result = cylinder_grasps
    mass = 0.7 * 0.5 * 20.0 / GRAVITY_M_S2
    runs = {
        held: result.simulate(0, mass_kg=mass, friction=0.5, squeeze_N=20.0,
                              settings=SimulationSettings(**{**SHORT.to_dict(), "hold_squeeze": held})).simulation
        for held in (False, True)
    }  # fmt: skip
    fixed, held = runs[False], runs[True]
    assert held.squeeze_N == pytest.approx(20.0, rel=0.05) and held.stays
    assert held.tighten != fixed.tighten  # the actuation moved under the load
    assert any("held the squeeze at 20 N" in note for note in held.notes)
    assert not any("held the squeeze" in note for note in fixed.notes)
    with pytest.raises(InputError, match="hold_squeeze"):
        SimulationSettings(hold_squeeze=1)
