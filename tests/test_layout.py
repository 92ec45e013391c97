"""The package layout's rules: imports run downwards only, and the ground floor is light.

Read from the source with :mod:`ast` (every ``import`` and ``from ... import``,
at module level or inside functions), so a violation anywhere fails.
"""

import ast
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _imports(path: pathlib.Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module)
            out.update(f"{node.module}.{alias.name}" for alias in node.names)
    return out


def _modules(package: str):
    for path in sorted((ROOT / package).rglob("*.py")):
        yield path.relative_to(ROOT), _imports(path)


@pytest.mark.parametrize("package", ["hinfdesign", "allocation"])
def test_libraries_never_import_studies(package):
    bad = [(str(p), sorted(i for i in imps if i.split(".")[0] == "studies")) for p, imps in _modules(package)]
    assert [b for b in bad if b[1]] == []


def test_hinfdesign_never_imports_allocation():
    bad = [(str(p), sorted(i for i in imps if i.split(".")[0] == "allocation")) for p, imps in _modules("hinfdesign")]
    assert [b for b in bad if b[1]] == []


def test_nothing_outside_the_cli_imports_it():
    bad = []
    for path, imps in _modules("studies"):
        if path.parts[:2] == ("studies", "cli") or path.name == "__main__.py":
            continue
        bad += [(str(path), i) for i in imps if i.startswith("studies.cli")]
    assert bad == []


def test_commands_do_not_import_each_other():
    bad = []
    for path, imps in _modules("studies"):
        if path.parts[:3] == ("studies", "cli", "commands"):
            bad += [(str(path), i) for i in imps if i.startswith("studies.cli.commands")]
    assert bad == []


@pytest.mark.parametrize("statement", ["import allocation; allocation.allocate", "import hinfdesign.errors",
                                       "import hinfdesign.validation", "import hinfdesign"])
def test_light_imports_load_no_control_cvxpy_or_matplotlib(statement):
    code = f"{statement}; import sys; print(sorted(m for m in ('control', 'cvxpy', 'matplotlib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def _cross_references():
    import re

    pattern = re.compile(r":(?:func|class|mod|data|meth|attr|exc):`~?((?:hinfdesign|studies|allocation)\.[\w.]+)`")
    for package in ("hinfdesign", "allocation", "studies"):
        for path in sorted((ROOT / package).rglob("*.py")):
            text = path.read_text()
            for match in pattern.finditer(text):
                yield str(path.relative_to(ROOT)), text[:match.start()].count("\n") + 1, match.group(1)


def _resolves(name: str) -> bool:
    import importlib

    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for attribute in parts[i:]:
                obj = getattr(obj, attribute)
        except AttributeError:
            return False
        return True
    return False


def test_every_docstring_cross_reference_names_something_that_exists():
    # a docstring that points at a module or name of an older layout sends the reader nowhere
    assert [ref for ref in _cross_references() if not _resolves(ref[2])] == []
