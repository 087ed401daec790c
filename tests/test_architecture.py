"""The layering and size rules: kernels import only numpy, numba, math and each other; no
module of derail/ over 600 lines, no function over 100 lines, the right-hand side under 80."""

import ast
from pathlib import Path

import derail

PACKAGE = Path(derail.__file__).parent
KERNELS = PACKAGE / "kernels"
ALLOWED = {"numpy", "numba", "math"}
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100
MAX_RHS_LINES = 80


def test_kernels_import_only_numeric_modules():
    for path in KERNELS.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level > 0:
                    continue  # relative import inside derail.kernels
                names = [node.module.split(".")[0]]
            else:
                continue
            bad = [n for n in names if n not in ALLOWED]
            assert not bad, f"{path.name} imports {bad}"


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
