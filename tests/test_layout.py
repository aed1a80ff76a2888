"""The package's layout rules (the README's "Layout"), checked on its source.

No module imports a private name of another, there is no import cycle, an
import inside a function only defers a heavy dependency (and says so), and
modules and functions stay small enough to read.
"""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import octgrasp_nlp
from octgrasp_nlp import InputError, UnsupportedMethod, grasp, load_problem, solve
from octgrasp_nlp.core.models import METHOD_SUPPORT, supported_methods
from octgrasp_nlp.core.options import METHODS

PACKAGE = Path(octgrasp_nlp.__file__).parent
ROOT = PACKAGE.parent


def _dotted(path: Path) -> str:
    """``octgrasp_nlp/grasping/search.py`` -> ``grasping.search`` (``__init__`` is its package)."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts) or "__init__"


FILES = {_dotted(path): path for path in PACKAGE.rglob("*.py")}
MODULES = {name: ast.parse(path.read_text()) for name, path in FILES.items()}


def _package_of(name: str) -> list[str]:
    """The package a module's relative imports start from, as parts."""
    parts = [] if name == "__init__" else name.split(".")
    return parts if FILES[name].name == "__init__.py" else parts[:-1]


def _relative_imports(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            yield node


def _targets(name: str, node: ast.ImportFrom) -> set[str]:
    """The package modules an import reads (a name imported from a package may be a module)."""
    base = _package_of(name)[: len(_package_of(name)) - (node.level - 1)]
    module = base + (node.module.split(".") if node.module else [])
    found = set()
    for alias in node.names:
        candidate = ".".join(module + [alias.name])
        found.add(candidate if candidate in FILES else ".".join(module) or "__init__")
    return found


def _runtime_imports(tree):
    """Relative imports outside ``if TYPE_CHECKING:`` blocks."""
    typing_only = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            typing_only |= {id(n) for n in ast.walk(node)}
    return [n for n in _relative_imports(tree) if id(n) not in typing_only]


def test_no_module_imports_a_private_name_of_another():
    offenders = [
        (name, node.module, alias.name)
        for name, tree in MODULES.items()
        for node in _relative_imports(tree)
        for alias in node.names
        if alias.name.startswith("_")
    ]
    assert offenders == []


def test_no_import_cycle():
    graph = {
        name: {target for node in _runtime_imports(tree) for target in _targets(name, node)} - {name}
        for name, tree in MODULES.items()
        if name != "__init__"
    }
    state: dict[str, int] = {}

    def visit(name, path):
        state[name] = 1
        for dep in sorted(graph.get(name, ())):
            assert state.get(dep) != 1, " -> ".join(path + [dep])
            if dep not in state:
                visit(dep, path + [dep])
        state[name] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])


def test_the_layers_hold():
    """import-linter's contracts in pyproject.toml: the layers, their independent siblings, and no
    plotting, mesh, FCL or cluster package in the numerical core."""
    lint = Path(sys.executable).with_name("lint-imports")
    command = [str(lint)] if lint.exists() else ["lint-imports"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "0 broken" in done.stdout


def test_at_most_eight_modules_at_the_top_and_every_layer_says_what_it_may_import():
    top = sorted(path.name for path in PACKAGE.glob("*.py"))
    assert len(top) <= 8, top
    layers = sorted(path.parent.name for path in PACKAGE.glob("*/__init__.py"))
    assert len(layers) >= 6
    for layer in layers:
        doc = ast.get_docstring(MODULES[layer]) or ""
        assert "May import:" in doc, layer


def test_imports_inside_functions_only_defer_heavy_dependencies_and_say_so():
    for name, tree in MODULES.items():
        lines = FILES[name].read_text().splitlines()
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    # the import's own line, or a comment earlier in the function, says why
                    said = any("eferred" in line for line in lines[func.lineno - 1 : node.lineno])
                    assert said, f"{name}:{node.lineno} imports inside {func.name} without saying why"


def test_functions_stay_small():
    # A module's size is no reason to split it (modules are split by concept); a function's is.
    for name, tree in MODULES.items():
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                size = node.end_lineno - node.lineno + 1
                assert size <= 65, f"{name}.{node.name} has {size} lines"


def test_the_package_exports_what_it_lists():
    assert set(octgrasp_nlp.__all__) == set(octgrasp_nlp._EXPORTS) | {"__version__"}
    for name in octgrasp_nlp.__all__:
        assert getattr(octgrasp_nlp, name) is not None
    # the function solve does not hide a module of the same name
    solver = importlib.import_module("octgrasp_nlp.solving.solver")
    assert octgrasp_nlp.solve is solver.solve and solver.DRIVERS.keys() == set(METHODS)


def test_help_imports_no_numerical_package():
    heavy = "('numpy', 'casadi', 'scipy', 'trimesh')"
    code = f"import sys, octgrasp_nlp.cli.commands; print(sorted(m for m in {heavy} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_an_unknown_method_is_an_input_error_everywhere():
    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    with pytest.raises(InputError, match="unknown method 'magic'"):
        solve(problem, method="magic")
    with pytest.raises(InputError, match="unknown method 'magic'"):
        grasp(ROOT / "problems" / "objects" / "disc.toml", method="magic", planes=4)


def test_an_objective_that_a_method_does_not_optimise_is_refused_not_ignored():
    # exact and sweep enumerate one representative per family: min-s1 and max-wrap would be ignored
    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    for method in ("exact", "sweep"):
        for objective in ("min-s1", "max-wrap"):
            with pytest.raises(InputError, match=f"objective {objective} is optimised by method nlp only"):
                solve(problem, method=method, objective=objective)
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "octgrasp_nlp",
            "solve",
            str(ROOT / "problems" / "table1-row1.toml"),
            "--method",
            "sweep",
            "--objective",
            "min-s1",
        ],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip().splitlines() == [
        "error: objective min-s1 is optimised by method nlp only: sweep gives one representative per family "
        "(objective feasible)"
    ]
    assert solve(problem, method="exact").objective == "feasible"


def test_a_method_that_does_not_handle_a_problem_names_the_alternatives():
    problem = load_problem(ROOT / "problems" / "table1-row1.toml")
    special = type(problem)(problem.robot, type(problem.model)(1, 3, special=True), problem.circle)
    for method in ("exact", "sweep"):
        with pytest.raises(UnsupportedMethod, match="supported here: nlp") as caught:
            solve(special, method=method)
        assert not isinstance(caught.value, ValueError) and caught.value.supported == ("nlp",)
    with pytest.raises(UnsupportedMethod, match="pins on k1 and phi1 only"):
        solve(problem, method="sweep", pins={1: 35.0})
    assert supported_methods(problem.robot, problem.model) == tuple(METHOD_SUPPORT)


def test_the_top_level_holds_only_the_projects_parts():
    """The README's layout (pyproject.toml, the package, problems, tests, results, docs, benchmarks);
    stray files committed at the top (a timing file and an empty log were, 2026-12-22) fail here."""
    try:
        tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    top = {line.split("/")[0] for line in tracked.splitlines() if line}
    expected = {".ci", ".gitignore", "CHANGELOG.md", "README.md", "benchmarks", "conftest.py", "docs", "octgrasp_nlp",
                "problems", "pyproject.toml", "results", "tests"}  # fmt: skip
    assert top == expected, sorted(top ^ expected)
