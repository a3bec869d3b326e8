"""House rules on the package structure, read from the source (every import statement, also those
inside functions): the physics packages know nothing of case files, run records, workflows or the
command line; only the CLI imports the commands; a case becomes physics objects in
:mod:`tfc.assembly`."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: packages that take SI parameter objects (spec §2–§13)
PHYSICS = ("tfc.air", "tfc.airbearing", "tfc.heat", "tfc.contact", "tfc.adhesion", "tfc.coupling", "tfc.dynamics",
           "tfc.geometry", "fem_models")
#: what sits above the physics: each may import what is left of it in this order, never what is right of it
FRONT = ("tfc.config", "tfc.assembly", "tfc.io", "tfc.workflows", "tfc.sweep", "tfc.commands", "tfc.cli")


def _modules():
    for top in ("tfc", "fem_models"):
        for path in sorted((ROOT / top).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            is_pkg = parts[-1] == "__init__"
            if is_pkg:
                parts = parts[:-1]
            yield ".".join(parts), is_pkg, path


def _imports(name: str, is_pkg: bool, path: Path):
    """``(line, imported module)`` of every import in a module, relative ones resolved."""
    package = name if is_pkg else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield node.lineno, target
            for a in node.names:   # ``from . import io`` imports a module
                yield node.lineno, f"{target}.{a.name}"


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


#: known breaches, each with the work that removes it (none left: the run record takes the job's citation
#: as an argument, :func:`tfc.workflows.base.run_record`; the engines that run workflow documents live in
#: :mod:`tfc.workflows.engines`, below the sweeps and the dynamic touch-down that use them)
PENDING: dict[tuple[str, str], str] = {}


def _layer(module: str) -> int | None:
    for k, pkg in enumerate(FRONT):
        if _within(module, pkg):
            return k
    return None


MODULES = list(_modules())


def test_the_source_tree_is_read():
    names = {m for m, _, _ in MODULES}
    assert {"tfc.assembly", "tfc.airbearing.setup", "fem_models.body", "tfc.cli"} <= names


@pytest.mark.parametrize("package", PHYSICS)
def test_physics_packages_import_no_front_module(package):
    bad = [f"{m}:{line} imports {t}" for m, p, f in MODULES if _within(m, package)
           for line, t in _imports(m, p, f) if _layer(t) is not None]
    assert not bad, "physics must not import config, assembly, io, workflows, sweep, commands or cli:\n" + \
        "\n".join(bad)


def test_front_layers_import_only_downward():
    bad = []
    for m, p, f in MODULES:
        own = _layer(m)
        if own is None:
            continue
        for line, t in _imports(m, p, f):
            other = _layer(t)
            if other is not None and other > own and not any(m == a and _within(t, b) for a, b in PENDING):
                bad.append(f"{m}:{line} ({FRONT[own]}) imports {t} ({FRONT[other]})")
    assert not bad, "a layer imports one above it (order: " + " < ".join(FRONT) + "):\n" + "\n".join(bad)


def test_only_the_cli_imports_the_commands():
    bad = [f"{m}:{line} imports {t}" for m, p, f in MODULES if not (_within(m, "tfc.commands") or m == "tfc.cli")
           for line, t in _imports(m, p, f) if _within(t, "tfc.commands")]
    assert not bad, "\n".join(bad)


def _exists(module: str) -> bool:
    path = ROOT.joinpath(*module.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def test_every_internal_import_names_a_module_that_exists():
    """A relative import left behind by a moved module fails here, not at run time in one branch."""
    bad = []
    for m, is_pkg, f in MODULES:
        package = m if is_pkg else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
            elif isinstance(node, ast.Import):
                target = node.names[0].name
            else:
                continue
            if target.split(".")[0] in ("tfc", "fem_models") and not _exists(target):
                bad.append(f"{m}:{node.lineno} imports {target}")
    assert not bad, "\n".join(bad)


def test_the_check_sees_a_violation(tmp_path):
    """The import reader resolves relative imports (the rule could otherwise pass by reading none)."""
    f = tmp_path / "m.py"
    f.write_text("from ..config.physics import air_properties\n\ndef g():\n    from ..workflows import base\n")
    got = [t for _, t in _imports("tfc.airbearing.m", False, f)]
    assert "tfc.config.physics" in got and "tfc.workflows" in got
    assert _layer("tfc.config.physics") == 0 and _layer("tfc.airbearing.setup") is None
