"""The docs runner (tests/docexamples.py) and the rules the pages keep.

The examples themselves run as their own test items (README.md and docs/*.md are collected through
the root conftest.py); these tests check that the runner compares what it should, and that the pages
use only what it knows and only the public API."""

import ast
import re

import docexamples as dx
import pytest

import octgrasp_nlp

PAGES = [dx.ROOT / "README.md", *sorted((dx.ROOT / "docs").glob("*.md"))]
#: block languages a page may use: run (console, python, output, file=...) or shown (the rest)
KNOWN = {"console", "python", "output", "bash", "toml", "jsonl", "json", "text", ""}


def blocks_of(path):
    return dx.fenced_blocks(path.read_text())


def test_ellipsis_matches_within_and_across_lines_and_ignores_trailing_spaces():
    assert dx.matches("ok, 2 solution(s), ... s\n", "ok, 2 solution(s), 1.046 s\n")
    assert dx.matches("first\n...\nlast\n", "first\nmiddle 1\nmiddle 2\nlast\n")
    assert dx.matches("a  \nb\n\n", "a\nb")
    assert not dx.matches("ok, 2 solution(s), ... s\n", "ok, 3 solution(s), 1.046 s\n")
    assert not dx.matches("", "something printed\n")


def test_a_refresh_keeps_masked_lines_that_still_match_and_masks_new_wall_times():
    old = "circle: ok, 2 family(ies), ... s\n  0 0.0221\n  1 0.0222\n"
    new = "circle: ok, 2 family(ies), 2.668 s\n  0 0.0231\n  1 0.0222\n  2 0.0300\n"
    assert dx.refreshed(old, new) == "circle: ok, 2 family(ies), ... s\n  0 0.0231\n  1 0.0222\n  2 0.0300\n"
    # a masked line that no longer matches is replaced, its new wall time masked again
    assert (
        dx.refreshed("circle: ok, 2 family(ies), ... s\n", "circle: infeasible, 0.5 s\n")
        == "circle: infeasible, ... s\n"
    )
    assert dx.refreshed("", "mug: ok, 3 grasp(s); 18 planes; 2.20 s\n") == "mug: ok, 3 grasp(s); 18 planes; ... s\n"
    compare = "nlp        3.005         1        1        3.24e-01  {0}  {}\n"
    assert dx.refreshed("", compare) == "nlp      ...         1        1        3.24e-01  {0}  {}\n"
    assert dx.matches(dx.refreshed("", compare), "nlp       14.027         1        1        3.24e-01  {0}  {}\n")


def test_console_blocks_split_into_commands_with_continuations():
    text = '$ octgrasp solve a.toml\nline 1\nline 2\n$ python -c "print(1)" \\\n  --flag\n1\n$ true\n'
    commands = dx.parse_console(text)
    assert [c.command for c in commands] == ["octgrasp solve a.toml\n", 'python -c "print(1)" \\\n  --flag\n', "true\n"]
    assert [c.expected for c in commands] == ["line 1\nline 2\n", "1\n", ""]
    with pytest.raises(ValueError, match="starts with"):
        dx.parse_console("output before any command\n")


def test_a_command_runs_as_the_checkout_with_its_exit_code(tmp_path):
    out = dx.run_command("octgrasp --version; python -c 'import octgrasp_nlp; print(octgrasp_nlp.__file__)'", tmp_path)
    assert out.splitlines() == [f"octgrasp {octgrasp_nlp.__version__}", str(dx.ROOT / "octgrasp_nlp" / "__init__.py")]
    assert dx.run_command("echo to stderr >&2; exit 3", tmp_path) == "to stderr\n[exit 3]\n"


def test_fences_give_language_flags_files_and_positions():
    text = "intro\n\n```toml file=c.toml\nmodel = 1\n```\n\n```python norun\nx = 1\n```\n\n```\nusage\n```\n"
    toml, norun, plain = dx.fenced_blocks(text)
    assert (toml.language, toml.attrs, toml.text, toml.line) == ("toml", {"file": "c.toml"}, "model = 1\n", 4)
    assert text[toml.start : toml.start + len(toml.text)] == "model = 1\n"
    assert (norun.language, norun.flags) == ("python", frozenset({"norun"}))
    assert plain.language == "" and plain.text == "usage\n"


def _regions(text):
    class Page:
        pass

    page = Page()
    page.text = text
    return list(dx.parse_page(page))


def test_a_python_block_takes_the_output_block_right_after_it_and_a_stray_output_fails():
    paired = _regions("```python\nprint(1)\n```\n\n```output\n1\n```\n")
    assert len(paired) == 1 and paired[0].evaluator is dx.evaluate_python and paired[0].parsed[1].text == "1\n"
    apart = _regions("```python\nprint(1)\n```\n\ntext between\n\n```output\n1\n```\n")
    assert [r.evaluator for r in apart] == [dx.evaluate_python, dx.stray_output]
    assert apart[0].parsed[1] is None  # so it must print nothing, and fails since it prints 1


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_block_is_of_a_known_kind(page):
    for block in blocks_of(page):
        assert block.language in KNOWN or "file" in block.attrs, f"{page.name}:{block.line}: ```{block.language}"
        assert block.flags <= {"norun"}, f"{page.name}:{block.line}: unknown flags {sorted(block.flags)}"


def _imports(source):
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("octgrasp_nlp"):
            yield node.module, [alias.name for alias in node.names]
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("octgrasp_nlp."):
                    yield alias.name, []


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_examples_use_the_public_api_only(page):
    for block in blocks_of(page):
        if block.language != "python":
            continue
        for module, names in _imports(block.text):
            assert module == "octgrasp_nlp", f"{page.name}:{block.line}: import from {module}, not octgrasp_nlp"
            missing = sorted(set(names) - set(octgrasp_nlp.__all__))
            assert not missing, f"{page.name}:{block.line}: {missing} not exported by octgrasp_nlp"


def test_names_the_docs_present_as_the_api_are_exported():
    # used by the examples of docs/online.md, objects.md, scripting.md, or named there as entry points
    named = "Planner PlanAnswer plan_approach disc_obstacle load_object model_radii first_solution supported_methods"
    for name in (named + " reach_map ReachMap ManifestError config_distance").split():
        assert name in octgrasp_nlp.__all__ and getattr(octgrasp_nlp, name) is not None


def test_the_readme_is_a_front_door():
    text = (dx.ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 300
    quick = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    blocks = dx.fenced_blocks(quick)
    assert len(blocks) == 1 and len(blocks[0].text.splitlines()) == 2
    # .ci/run installs the test extras and runs this line's test command
    assert blocks[0].text.splitlines()[1] == "pip install -e '.[test]' && python -m pytest -q"
    assert re.search(r"!\[[^\]]+\]\((results|docs)/[^)]+\.png\)", text), "one picture"
    runnable = [b for b in dx.fenced_blocks(text) if b.language in ("console", "python")]
    assert len(runnable) >= 3  # a circle, a mesh, a script
    assert len(list((dx.ROOT / "docs").glob("*.md"))) >= 4


def _anchors(text):
    """GitHub's heading anchors: lower case, punctuation dropped, spaces as hyphens."""
    headings = (line.lstrip("#").strip().lower() for line in text.splitlines() if line.startswith("#"))
    return {re.sub(r"[^\w\- ]", "", h).replace(" ", "-") for h in headings}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_links_between_pages_lead_somewhere(page):
    text = page.read_text()
    for target, anchor in re.findall(r"\]\(([^)#\s]*)(#[^)\s]+)?\)", text):
        if target.startswith("http"):
            continue
        path = (page.parent / target).resolve() if target else page
        assert path.exists(), f"{page.name}: link to {target}"
        if anchor and path.suffix == ".md":
            assert anchor[1:] in _anchors(path.read_text()), f"{page.name}: link to {target}{anchor}"


def _documented_fields(page):
    """The field names of each table of docs/formats.md, in order: the first column's `name`."""
    tables, current = [], None
    for line in page.read_text().splitlines():
        if line.startswith("| field |"):
            current = set()
            tables.append(current)
        elif line.startswith("| `") and current is not None:
            current.add(line.split("`")[1])
        elif not line.startswith("|"):
            current = None
    return tables


def test_the_formats_page_names_every_field_of_the_answers_and_no_other(tmp_path):
    """docs/formats.md's tables against real answers, both ways: a grasp among obstacles with an
    approach (the optional fields), a plain one, and a solve."""
    import json
    import subprocess
    import sys

    top, grasp, quality, stats, solve_top, solution = _documented_fields(dx.ROOT / "docs" / "formats.md")
    blocked = tmp_path / "blocked.toml"
    blocked.write_text(
        '[object]\nshape = "cylinder"\nradius = 20.0\nheight = 4.0\nat = [45.0, 37.5, 60.0]\n'
        "rotation = [0.0, -0.585217095432, 0.0]\n\n"
        '[[obstacle]]\nname = "block"\nshape = "box"\nextents = [4.0, 4.0, 4.0]\ntranslation = [-23.0, -22.5, -1.0]\n'
    )

    def answer(*args):
        command = [sys.executable, "-m", "octgrasp_nlp", *args, "--json", "-"]
        return json.loads(subprocess.run(command, capture_output=True, text=True, check=True, cwd=dx.ROOT).stdout)

    fast = ["--planes", "4", "--top", "2", "--mass", "0.2", "--quiet"]
    answers = [answer("grasp", str(blocked), *fast, "--approach"), answer("grasp", "problems/objects/disc.toml", *fast)]
    assert all(a["grasps"] for a in answers)
    seen = {
        "top": set().union(*(a.keys() for a in answers)),
        "grasp": set().union(*(g.keys() for a in answers for g in a["grasps"])),
        "quality": set().union(*(g["quality"].keys() for a in answers for g in a["grasps"])),
        "stats": set().union(*(a["stats"].keys() for a in answers)),
    }
    assert seen == {"top": top, "grasp": grasp, "quality": quality, "stats": stats}
    solved = answer("solve", "problems/table1-row1.toml")
    assert (set(solved), set().union(*(s.keys() for s in solved["solutions"]))) == (solve_top, solution)
