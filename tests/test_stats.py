"""Typed stats (:mod:`octgrasp_nlp.core.stats`): the keys, their order and dict-style reading."""

from __future__ import annotations

import json

from octgrasp_nlp.exact.familymap import MapStats
from octgrasp_nlp.grasping.stats import GraspStats, WorldStats
from octgrasp_nlp.solving.stats import ExactStats, NearFitStats, NearStats, NlpStats, NoFitStats, SweepStats


def test_fields_are_the_keys_in_order_optional_ones_only_when_set():
    stats = ExactStats(MapStats(12, 2), grid=[3, 4])
    assert list(stats.to_dict().items()) == [
        ("map_solutions", 12), ("map_families", 2), ("grid", [3, 4]), ("family_method", "map")
    ]  # fmt: skip
    stats["stopped_by_time_limit"] = True  # a field, set by its key
    assert list(stats)[-1] == "stopped_by_time_limit" and stats.stopped_by_time_limit is True
    # Model 2: the measure before the family method, as the JSON always had it
    assert list(ExactStats(model2_measure=0.5, family_method="distinct")) == ["model2_measure", "family_method"]
    assert list(SweepStats(candidates=3, family_method="distinct")) == ["candidates", "family_method"]
    assert list(NlpStats(family_method="distinct", reason="none")) == ["family_method", "reason"]


def test_no_fit_paths_keep_their_own_key_orders():
    assert NoFitStats().to_dict() == {
        "ipopt_calls": 0, "ipopt_successes": 0, "reason": "no curvature of the on-circle sections fits the circle"
    }  # fmt: skip
    near = NearStats(NearFitStats(), reference=[[1.0, 2.0, 3.0]])
    assert list(near) == ["reason", "ipopt_calls", "reference", "nearest_per_family", "distance"]
    assert near["distance"] is None  # present, null: no answer passed


def test_a_stats_reads_like_its_dict_and_takes_later_keys():
    world = WorldStats(1, {"box1": 4})
    stats = GraspStats(*range(14), {"1": {"map": 2}}, 0, 1.5, world=world)
    keys = list(stats)
    assert keys[:3] == ["pairs", "screened", "refined"] and keys[-2:] == ["walled_pairs", "blocked_members"]
    assert stats["screened"] == 1 and stats.get("missing", "no") == "no" and "hold_cpu_ms" in stats
    stats["approach"] = {"free": True}  # a later stage's key, after the fields
    assert list(stats)[-1] == "approach" and stats == json.loads(json.dumps(stats.to_dict()))
    assert list(GraspStats(*range(14), {}, 0, 0.0))[-1] == "hold_cpu_ms"  # no world: no world keys
