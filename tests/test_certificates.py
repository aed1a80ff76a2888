"""Lipschitz certificates (:mod:`grasping.certificates`): a member they prove sinking is one the exact
check rejects, in the same section, and the search's answer is the one it gives without them."""

import numpy as np
import pytest
import trimesh

from octgrasp_nlp import grasp_object
from octgrasp_nlp.grasping import certificates, pipeline, search
from octgrasp_nlp.grasping.certificates import CERTIFICATE_MARGIN_CM, Witnesses
from octgrasp_nlp.objects.collision import ObjectModel, check_contact
from octgrasp_nlp.objects.loading import make_object

WIDTH, DELTA = 6.0, 0.5  # the OctArm's, cm


@pytest.fixture(scope="module")
def box():
    """A 20 x 8 x 30 cm box, tilted (the benchmark's cereal box): on 2 planes its circles' families
    are rejected at its edges, most of their members by certificates."""
    return make_object(trimesh.creation.box(extents=[20.0, 8.0, 30.0]), at=[30.0, 37.5, 60.0], rotation=[0.2, 0.1, 0.3])


def test_every_certified_member_is_rejected_by_the_exact_check_in_the_same_section(box, monkeypatch):
    certified = []
    free = search._free

    def recording(target, grasp_model, config, backbone=None, floor=None, witnesses=None, member=None):
        before = 0 if witnesses is None else witnesses.certified
        out = free(target, grasp_model, config, backbone, floor, witnesses, member)
        if witnesses is not None and witnesses.certified > before:
            certified.append((target.object_model, grasp_model.first_on_circle, config, backbone, floor, out))
        return out

    monkeypatch.setattr(search, "_free", recording)
    monkeypatch.setattr(search, "BULK_CERTIFY", False)  # each member through _free (see the next test)
    result = grasp_object(box, planes=2)
    assert result.stats["certified"] == len(certified) > 100
    for model, first, config, backbone, floor, (member, sunk, blocker) in certified:
        assert member is None and blocker is None
        fast = check_contact(model, config, WIDTH, DELTA, first, complete=False, backbone=backbone, floor=floor)
        full = check_contact(model, config, WIDTH, DELTA, first)  # every sample measured, no bounds
        assert not fast.accepted and not full.accepted
        assert fast.sunk == full.sunk == sunk  # the first sinking section in the check's order: the one counted


@pytest.mark.parametrize("both", [False, True])
def test_a_proved_section_is_the_answer_only_when_the_sections_checked_before_it_are_clear(both):
    """Three straight 10 cm sections along x (the circle's is the third, checked first, then the
    first, then the second); a block 2 cm beside the second section's middle (inside its shrunk
    radius 2.5 cm), and with ``both`` another beside the third's.  A witness on the first block
    proves the second section sinking: without the other block that is the answer, without FCL
    on it; with it the exact check of the third finds it first, as the check without certificates."""
    blocks = [trimesh.creation.box(bounds=[[13.0, 2.0, -2.0], [17.0, 6.0, 2.0]])]
    if both:
        blocks.append(trimesh.creation.box(bounds=[[23.0, 2.0, -2.0], [27.0, 6.0, 2.0]]))
    model = ObjectModel(trimesh.util.concatenate(blocks))
    config = np.array([[0.0, 10.0, 0.0]] * 3)  # kappa, length (cm), phi: straight, no sagitta
    backbone = np.stack([np.linspace([10.0 * i, 0, 0], [10.0 * (i + 1), 0, 0], 9) for i in range(3)])  # (3, 9, 3)
    floor = model.distance_floor(backbone)
    witnesses = Witnesses(WIDTH, DELTA)
    witnesses.watch([0], backbone[None], floor[None], config[None])
    witnesses.points, witnesses.offsets = np.array([[15.0, 2.0, 0.0]]), np.zeros(1)  # on the first block
    assert witnesses.proved(0).tolist() == [False, True, False]
    exact = check_contact(model, config, WIDTH, DELTA, 2, complete=False, backbone=backbone, floor=floor)
    assert exact.sunk == (2 if both else 1)
    assert witnesses.sunk(0, model, backbone, floor, 2) == exact.sunk
    assert witnesses.certified == (0 if both else 1)
    found = witnesses.points[1:]  # the exact rejection's: the block's point nearest to its deepest sample
    if both:  # samples 1.25 cm apart from x = 20: those at 23.75, 25 and 26.25 are 2 cm from the face y = 2
        assert np.allclose(found, [[23.75, 2.0, 0.0]])
    else:
        assert len(found) == 0


def test_runs_certified_at_once_give_the_answer_and_counts_of_one_by_one(box, monkeypatch):
    counts = []
    search_circle = search.search_circle

    def recording(*args):
        found = search_circle(*args)
        names = ("tried", "discarded", "checked", "certified", "free", "penetrating")
        counts.append([getattr(found, k) for k in names])
        return found

    monkeypatch.setattr(pipeline, "search_circle", recording)
    at_once = grasp_object(box, planes=2).to_dict(timing=False)
    monkeypatch.setattr(search, "BULK_CERTIFY", False)
    one_by_one = grasp_object(box, planes=2).to_dict(timing=False)
    assert at_once["stats"]["certified"] > 100
    assert at_once == one_by_one  # counts of checks and certified members included
    half = len(counts) // 2
    assert half > 0 and counts[:half] == counts[half:]  # and the members counted sinking in each section


def test_certificates_change_only_the_counts_of_checks(box, monkeypatch):
    with_them = grasp_object(box, planes=2).to_dict(timing=False)
    monkeypatch.setattr(Witnesses, "proved", lambda self, member: np.zeros(len(self.shrunk(member)), dtype=bool))
    monkeypatch.setattr(Witnesses, "proved_in", lambda self, members, section: np.zeros(len(members), dtype=bool))
    without = grasp_object(box, planes=2).to_dict(timing=False)
    counts, plain = with_them.pop("stats"), without.pop("stats")
    assert counts["certified"] > 0 and plain["certified"] == 0
    assert counts["fcl_checks"] + counts["certified"] == plain["fcl_checks"]
    assert {k: v for k, v in counts.items() if k not in ("fcl_checks", "certified")} == {
        k: v for k, v in plain.items() if k not in ("fcl_checks", "certified")
    }
    assert with_them == without and with_them["grasps"]  # the grasps, status and reason


def test_the_chords_ball_bounds_leave_the_witnesses_as_they_were(box, monkeypatch):
    # Witnesses.add asks FCL for the nearest point of only the chords its ends' balls do not
    # prove clear: the others' points are never taken, so the witnesses and every count stay
    taken = []
    real = Witnesses._take

    def recording(self, points, distance, nearest):
        taken.append(np.array(points))
        return real(self, points, distance, nearest)

    monkeypatch.setattr(Witnesses, "_take", recording)
    asked = []
    nearest = ObjectModel.segment_nearest
    monkeypatch.setattr(ObjectModel, "segment_nearest", lambda self, a, b: asked.append(1) or nearest(self, a, b))
    filtered = grasp_object(box, planes=2).to_dict(timing=False)
    witnesses, filtered_asks = taken[:], len(asked)
    taken.clear()
    asked.clear()
    monkeypatch.setattr(certificates, "ball_clearance", lambda da, db, length: np.full(len(length), -np.inf))
    plain = grasp_object(box, planes=2).to_dict(timing=False)
    assert filtered == plain and filtered["stats"]["certified"] > 0
    assert len(witnesses) == len(taken) and all(np.array_equal(a, b) for a, b in zip(witnesses, taken))
    assert filtered_asks < len(asked)


def test_a_chord_is_proved_sinking_exactly_when_a_witness_is_inside_its_shrunk_capsule():
    """Closed form: a straight section (no sagitta: radius w/2 - delta = 2.5 cm) along x from 0 to
    2 cm; a witness at height h above x = 1.5 is h from the chord, one beyond its end at x = 3 is
    sqrt(1 + h^2); the proof needs that plus the witness's distance below 2.5 cm by the margin."""
    radius = WIDTH / 2 - DELTA
    backbone = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]])  # (1 section, 3 samples, 3)
    config = np.array([[[0.0, 2.0, 0.0]]])  # kappa 0: a straight section, no sagitta
    cases = [  # (witness, its distance to the surface, proved)
        ([1.5, radius - 2 * CERTIFICATE_MARGIN_CM, 0.0], 0.0, True),
        ([1.5, radius - CERTIFICATE_MARGIN_CM / 2, 0.0], 0.0, False),  # within the margin: not proved
        ([1.5, 0.0, 2.0], 0.4, True),  # 2 + 0.4 < 2.5
        ([1.5, 0.0, 2.0], 0.6, False),
        ([3.0, 2.2, 0.0], 0.0, True),  # sqrt(1 + 4.84) = 2.417 < 2.5 (the end, not the line)
        ([3.0, 2.4, 0.0], 0.0, False),  # sqrt(1 + 5.76) = 2.6 > 2.5, though 2.4 from the line
    ]
    for point, offset, proved in cases:
        witnesses = Witnesses(WIDTH, DELTA)
        witnesses.watch([7], backbone[None], np.zeros((1, 1, 3)), config)  # floors 0: every chord unsure
        witnesses.points, witnesses.offsets = np.array([point]), np.array([offset])
        assert witnesses.proved(7).tolist() == [proved], (point, offset)
