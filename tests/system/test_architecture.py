"""The layering and size rules. The import contract is read from pyproject.toml
(``[tool.importlinter]``: imports run down the layers cli, report, studies | plot, run, then
contact | track | vehicle, io, errors, kernels) and checked by import-linter; grimp's import
graph (every import, those inside functions too) shows that the kernels import only numpy,
numba, math and each other and that no module imports one that imports it back. Sizes: no
module of derail/ over 600 lines (of derail/studies/ over 350), no function over 100 lines,
the right-hand side under 80. The tests are laid out like the package: every module has its
test module, tests/<subpackage>/test_<module>.py."""

import ast
from pathlib import Path

import grimp
import pytest

import derail

PACKAGE = Path(derail.__file__).parent
ROOT = PACKAGE.parent
KERNELS = PACKAGE / "kernels"
#: (collections: the kernels' named results, ``namedtuple``, which Numba compiles as tuples)
ALLOWED = {"numpy", "numba", "math", "collections"}
#: the decorator module reads NUMBA_DISABLE_JIT to give plain functions without importing
#: Numba (``derail creep``); the cache's locator names its folder by the kernels' source;
#: no kernel does I/O
ALSO_ALLOWED = {"derail.kernels._jit": {"os"},
                "derail.kernels._cache": {"os", "hashlib", "pathlib", "functools", "sys"}}
MAX_MODULE_LINES = 600
#: a study is a short definition over the engine (issue 37)
MAX_STUDY_MODULE_LINES = 350
MAX_FUNCTION_LINES = 100
MAX_RHS_LINES = 80


@pytest.fixture(scope="module")
def graph():
    return grimp.build_graph("derail", include_external_packages=True)


def test_import_contract_is_kept():
    from importlinter.api import read_configuration  # noqa: F401  (import-linter installed)
    from importlinter.cli import lint_imports

    assert lint_imports(config_filename=str(ROOT / "pyproject.toml")) == 0


def test_kernels_import_only_numeric_modules(graph):
    bad = {}
    for m in sorted(graph.modules):
        if not m.startswith("derail.kernels"):
            continue
        ok = ALLOWED | ALSO_ALLOWED.get(m, set())
        out = [i for i in graph.find_modules_directly_imported_by(m)
               if not i.startswith("derail.kernels") and i.split(".")[0] not in ok]
        if out:
            bad[m] = sorted(out)
    assert not bad, bad


def test_no_module_imports_one_that_imports_it_back(graph):
    ours = sorted(m for m in graph.modules if m.startswith("derail"))
    cycles = sorted({tuple(sorted((a, b))) for a in ours
                     for b in graph.find_modules_directly_imported_by(a)
                     if b.startswith("derail") and b != "derail"
                     and graph.chain_exists(importer=b, imported=a)})
    assert not cycles, cycles


def test_subpackages_show_the_layers():
    subs = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert subs >= {"cli", "contact", "kernels", "plot", "run", "studies", "track", "vehicle"}
    # (a command's module is named after its command, as the study it runs is: cli/ apart)
    names = [p.stem for p in PACKAGE.rglob("*.py") if p.stem != "__init__"
             and p.parent.name != "cli"]
    dup = sorted({n for n in names if names.count(n) > 1} | (set(names) & subs))
    assert not dup, f"two modules (or a module and a subpackage) named {dup}"


def _functions(tree):
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node, node.end_lineno - node.lineno + 1


def test_module_and_function_sizes():
    too_long = []
    for path in sorted(PACKAGE.rglob("*.py")):
        src = path.read_text()
        n = len(src.splitlines())
        if n > MAX_MODULE_LINES:
            too_long.append(f"{path.relative_to(PACKAGE)}: {n} lines")
        for fn, lines in _functions(ast.parse(src)):
            if lines > MAX_FUNCTION_LINES:
                too_long.append(f"{path.relative_to(PACKAGE)}::{fn.name}: {lines} lines")
    assert not too_long, too_long


def test_studies_are_short_and_sweep_only_through_the_engine():
    """Every study module is a short definition over the engine, and only the engine hands
    tasks to the executor: there is one sweep driver."""
    for path in sorted((PACKAGE / "studies").rglob("*.py")):
        text = path.read_text()
        assert len(text.splitlines()) <= MAX_STUDY_MODULE_LINES, path.name
        if path.name not in ("driver.py", "executor.py"):
            assert ".map(" not in text, f"{path.name} drives the executor itself"
            assert "import derail.plot" not in text and "from derail.plot" not in text


def test_rhs_is_short():
    tree = ast.parse((KERNELS / "dynamics.py").read_text())
    sizes = {fn.name: lines for fn, lines in _functions(tree)}
    assert sizes["rhs"] < MAX_RHS_LINES


def test_cli_help_does_not_compile_kernels():
    import subprocess
    import sys

    code = ("import sys; from derail.cli import app\n"
            "assert 'derail.kernels.fastsim' not in sys.modules\n"
            "assert 'numba' not in sys.modules, 'numba imported by the CLI module'\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_every_module_has_its_test_module():
    """derail/SUB/MOD.py is tested in tests/SUB/test_MOD.py (derail/MOD.py in
    tests/test_MOD.py; a leading underscore dropped); the end-to-end suites are in
    tests/system/."""
    tests = ROOT / "tests"
    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if path.name.startswith("__"):  # __init__, __main__
            continue
        want = tests.joinpath(*rel.parts[:-1], f"test_{path.stem.lstrip('_')}.py")
        if not want.exists():
            missing.append(str(want.relative_to(ROOT)))
    assert not missing, f"modules without their test module: {missing}"


def _top_level_names(path: Path) -> tuple:
    """(names a module defines at its top level, names it imports there)."""
    defined, imported = set(), set()
    for node in ast.parse(path.read_text()).body:
        for n in [node] + [s for s in ast.walk(node) if isinstance(node, ast.If | ast.Try)]:
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                defined.add(n.name)
            elif isinstance(n, ast.Assign | ast.AnnAssign):
                targets = n.targets if isinstance(n, ast.Assign) else [n.target]
                defined |= {t.id for tgt in targets for t in ast.walk(tgt)
                            if isinstance(t, ast.Name)}
            elif isinstance(n, ast.ImportFrom | ast.Import):
                imported |= {a.asname or a.name for a in n.names}
    return defined, imported


def _module_source(module: str):
    base = ROOT.joinpath(*module.split("."))
    if (base / "__init__.py").exists():
        return base, base / "__init__.py"
    return base, base.with_suffix(".py") if base.with_suffix(".py").exists() else None


def test_a_module_alias_reads_only_what_its_module_defines():
    """``lc.CurveOptions`` through a module that only imports it is the second path of a
    name too: each attribute read on a derail module (``from derail.studies.curves import
    limit_curve as lc``) is defined in that module."""
    stand_for_others = {"derail", "derail.cli"}
    bad = []
    for path in [p for d in ("derail", "tests", "scripts", "benchmarks")
                 for p in sorted((ROOT / d).rglob("*.py"))]:
        tree = ast.parse(path.read_text())
        aliases = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                aliases |= {a.asname: a.name for a in node.names
                            if a.asname and a.name.split(".")[0] == "derail"}
            elif (isinstance(node, ast.ImportFrom) and node.level == 0 and node.module
                  and node.module.split(".")[0] == "derail"):
                for a in node.names:
                    full = f"{node.module}.{a.name}"
                    if _module_source(full)[1] is not None:
                        aliases[a.asname or a.name] = full
        for node in ast.walk(tree):
            if not (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases
                    and aliases[node.value.id] not in stand_for_others):
                continue
            base, source = _module_source(aliases[node.value.id])
            defined, _ = _top_level_names(source)
            if node.attr not in defined and not (base / f"{node.attr}.py").exists():
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {node.value.id}."
                           f"{node.attr} ({aliases[node.value.id]})")
    assert not bad, bad


def test_each_name_has_one_import_path():
    """A name is imported from the module that defines it, never through one that imports it
    (a re-export gives a name two paths, and a monkeypatch of one misses the other). The
    package's lazy API (``from derail import limit_curve``) and the CLI's app are the two
    places that stand for others."""
    stand_for_others = {"derail", "derail.cli"}
    files = [p for d in ("derail", "tests", "scripts", "benchmarks")
             for p in sorted((ROOT / d).rglob("*.py"))]
    bad = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if not (isinstance(node, ast.ImportFrom) and node.level == 0 and node.module
                    and node.module.split(".")[0] == "derail"
                    and node.module not in stand_for_others):
                continue
            base, source = _module_source(node.module)
            defined, _ = _top_level_names(source)
            for a in node.names:
                if a.name not in defined and not (base / f"{a.name}.py").exists() and not (
                        base / a.name / "__init__.py").exists():
                    bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: {a.name} from "
                               f"{node.module}")
    assert not bad, bad


def test_every_public_method_says_what_it_does():
    """A public class's public methods carry a docstring (27 did not: Executor.map,
    Store.write, the options' validated, ...)."""
    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for cls in ast.parse(path.read_text()).body:
            if isinstance(cls, ast.ClassDef) and not cls.name.startswith("_"):
                missing += [f"{path.relative_to(PACKAGE)}:{cls.name}.{f.name}" for f in cls.body
                            if isinstance(f, ast.FunctionDef) and not f.name.startswith("_")
                            and ast.get_docstring(f) is None]
    assert not missing, missing
