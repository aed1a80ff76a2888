import math

import pytest

from octgrasp_nlp import InputError, Robot, Section, octarm, suitable_models
from octgrasp_nlp.core.robot import robot_from_dict


def test_octarm_has_the_corrected_kappa2_range():
    arm = octarm()
    assert arm.sections[1].kappa == (-0.0327, 0.0379)
    # Table II uses these, so the range must admit them
    for kappa in (0.0324, 0.0143, 0.0056):
        assert arm.sections[1].kappa[0] <= kappa <= arm.sections[1].kappa[1]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"kappa": (0.1, -0.1), "length": (1.0, 2.0)}, "lo > hi"),
        ({"kappa": (-0.1, 0.1), "length": (0.0, 2.0)}, "must be > 0"),
        ({"kappa": (-0.1, math.nan), "length": (1.0, 2.0)}, "not finite"),
        ({"kappa": (-0.1, 0.1), "length": (1.0, 2.0), "phi": (-4.0, 0.0)}, r"\[-pi, pi\]"),
    ],
)
def test_bad_sections_are_rejected(kwargs, match):
    with pytest.raises(InputError, match=match):
        Section(**kwargs)


def test_bad_width_is_rejected():
    with pytest.raises(InputError, match="width"):
        Robot(sections=octarm().sections, width=0.0)


def test_robot_from_table():
    arm = robot_from_dict({"width": 5.0, "sections": [{"kappa": [-0.1, 0.1], "length": [10.0, 20.0]}] * 4})
    assert arm.n_sections == 4 and arm.width == 5.0 and arm.sections[0].full_turn
    with pytest.raises(InputError, match="missing length"):
        robot_from_dict({"sections": [{"kappa": [-0.1, 0.1]}]})


def test_size_conditions_of_table1():
    # eq. (1): 32.5 <= pi r <= 53.5 for r = 22.5 (70.7 cm) fails with a = 1 but
    # holds with a = 0.7 (49.5 cm); r = 30.83 with a = 1: 96.9 cm fits sections 2+3 (59..97.5)
    arm = octarm()
    assert 1 in suitable_models(22.5, arm, wrap=0.7)
    assert 1 not in suitable_models(22.5, arm, wrap=1.0)
    assert 2 in suitable_models(30.83, arm, wrap=1.0)
    with pytest.raises(InputError):
        suitable_models(22.5, arm, wrap=2.5)


def test_a_robot_files_errors_name_the_file_and_the_key_meant(tmp_path, capsys):
    """A new user's (2026-12-22): an object file given as --robot was "[robot] has unknown keys:
    object", and a section's misspelt limit was named without the file or the key it meant."""
    from octgrasp_nlp.cli import main

    typo = tmp_path / "arm.toml"
    typo.write_text("[robot]\n[[robot.sections]]\nkappa = [-0.1, 0.1]\nlength = [10, 50]\nmax_bend_Nm = 3\n")
    assert main(["solve", "problems/table1-row1.toml", "--robot", str(typo)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {typo}: robot section 1 has unknown keys: max_bend_Nm (known: kappa")
    assert err.endswith("; did you mean max_bending_Nm?\n")
    assert main(["solve", "problems/table1-row1.toml", "--robot", "problems/objects/disc.toml"]) == 2
    assert capsys.readouterr().err == (
        "error: problems/objects/disc.toml is an object file ([object]), not an arm description: give it as the "
        "object, and --robot a file with a [robot] table\n"
    )
