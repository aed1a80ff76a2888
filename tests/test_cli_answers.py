"""What the grasp answer records and what the command line refuses up front (the new-user trial)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from octgrasp_nlp.cli.commands import main

ROOT = Path(__file__).resolve().parents[1]
DISC = str(ROOT / "problems" / "objects" / "disc.toml")
FAST = ["--planes", "8", "--wrap", "0.7", "--top", "1", "--no-timing"]


def test_the_answer_records_friction_and_gravity_as_the_batch_header_names_them(capsys):
    assert main(["grasp", DISC, *FAST, "--friction", "0.9", "--gravity", "3", "0", "-4", "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["friction"] == 0.9
    assert data["gravity"] == [0.6, 0.0, -0.8]  # the unit vector along (3, 0, -4)
    assert math.isclose(math.hypot(*data["gravity"]), 1.0)
    assert main(["grasp", DISC, *FAST, "--friction", "0.9", "--gravity", "3", "0", "-4"]) == 0
    weight = [line for line in capsys.readouterr().out.splitlines() if line.startswith("object ")]
    assert len(weight) == 1 and "safety factor 2, mu 0.9, gravity (0.6, 0, -0.8); arm limits" in weight[0]
