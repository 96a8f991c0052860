"""The shape of ``pipeline/``: no import cycle, no private name imported from another of its
modules, and no import of its own modules inside a function (the way to dodge a cycle)."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

from helpers import ROOT
from mutations import MUTATIONS


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(package: Path) -> tuple[dict[str, set[str]], list[str], list[str]]:
    """(module -> the package's modules it imports, private names imported across modules,
    imports of the package's own modules inside a function or class) of the package at
    ``package``.
    Importing ``a.b.c`` runs the ``__init__`` of ``a`` and ``a.b`` too, so those are edges of
    the graph as well."""
    root, top = package.parent, package.name
    modules = {module_name(p, root): p for p in package.rglob("*.py")}
    private, local, edges = [], [], {m: set() for m in modules}
    for name, path in modules.items():
        tree = ast.parse(path.read_text())
        # a module's own level, and its entry block (``if __name__ == "__main__":``, where a
        # module run as a script may import itself by its name, for pickling)
        top_level = {id(n) for n in tree.body} | {
            id(n) for block in tree.body if isinstance(block, ast.If)
            and ast.unparse(block.test) == "__name__ == '__main__'" for n in block.body}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(top):
                targets = []
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    targets.append(full if full in modules else node.module)
                    if alias.name.startswith("_") and full not in modules:
                        private.append(f"{name}: {node.module}.{alias.name}")
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith(top)]
            else:
                continue
            if targets and id(node) not in top_level:
                local.append(f"{name}: {', '.join(targets)} (line {node.lineno})")
            for target in targets:
                parts = target.split(".")
                edges[name] |= {m for i in range(1, len(parts) + 1)
                                if (m := ".".join(parts[:i])) in modules and m != name}
    return edges, private, local


def import_findings(package: Path) -> tuple[list[str], list[str], list[list[str]]]:
    """(private names imported across modules, function-local imports of the package's own
    modules, import cycles) of the package at ``package`` (:func:`import_graph`)."""
    edges, private, local = import_graph(package)
    cycles, state = [], {}

    def visit(module: str, stack: list[str]) -> None:
        state[module] = "open"
        stack.append(module)
        for other in sorted(edges[module]):
            if state.get(other) == "open":
                cycles.append([*stack[stack.index(other):], other])
            elif other not in state:
                visit(other, stack)
        stack.pop()
        state[module] = "done"

    for module in sorted(edges):
        if module not in state:
            visit(module, [])
    return private, local, cycles


def test_pipeline_has_no_cycle_private_import_or_local_import():
    private, local, cycles = import_findings(ROOT / "pipeline")
    assert private == [] and local == [] and cycles == []


#: What each layer of pipeline/ may import of the pipeline (its package docstrings say so):
#: the package itself is always allowed (its ``__init__`` runs on any import from it).
LAYERS = {
    "pipeline.schema": (),
    "pipeline.build": ("pipeline.schema",),
    "pipeline.job": ("pipeline.schema", "pipeline.build", "pipeline.job"),
    "pipeline.results": ("pipeline.job",),
    "pipeline.launch": ("pipeline.schema", "pipeline.build", "pipeline.job", "pipeline.launch"),
}
#: The one exception: the plugin shims register the optimiser's sweeper too.
SHIMS = "pipeline.launch.plugins.hydra_plugins.lsd_study"


def layer_violations(edges: dict[str, set[str]]) -> list[str]:
    """``module -> imported`` for each import a module's layer (:data:`LAYERS`) forbids."""
    found = []
    for module, imported in edges.items():
        layer = next((k for k in LAYERS if module == k or module.startswith(k + ".")), None)
        if layer is None:
            continue  # the tools at the top level may import any layer
        exact = {"pipeline", *(("pipeline.optimise",) if module == SHIMS else ())}
        found += [f"{module} -> {other}" for other in sorted(imported) if other not in exact
                  and not any(other == a or other.startswith(a + ".") for a in LAYERS[layer])]
    return found


def test_pipeline_layers_import_only_the_layers_below():
    edges, _, _ = import_graph(ROOT / "pipeline")
    assert layer_violations(edges) == []
    assert layer_violations({"pipeline.build": {"pipeline.launch.cli"},
                             "pipeline.results": {"pipeline.report.kit", "pipeline.job"}}) \
        == ["pipeline.build -> pipeline.launch.cli", "pipeline.results -> pipeline.report.kit"]


def test_the_check_sees_each_kind_of_finding(tmp_path):
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from pkg.b import helper\n_hidden = 1\n")
    (package / "b.py").write_text("from pkg.a import _hidden\n\ndef helper():\n"
                                  "    from pkg import a\n    return a\n")
    (package / "c.py").write_text("if __name__ == '__main__':\n    from pkg import c\n")
    private, local, cycles = import_findings(package)
    assert private == ["pkg.b: pkg.a._hidden"]
    assert local == ["pkg.b: pkg.a (line 4)"]
    assert ["pkg.a", "pkg.b", "pkg.a"] in cycles


#: How a file would speak of the team's work rather than of the project.
#: (spelt in pieces, so that this file does not match itself)
WORK = ("sess" "ion", "iss" "ue")
WORK_WORDS = re.compile(rf"\b(?:{'|'.join(WORK)})s?\b", re.IGNORECASE)


def work_mentions(paths: list[Path]) -> list[str]:
    """``path:line`` of each text line in ``paths`` that speaks of the team's work
    (:data:`WORK`)."""
    found = []
    for path in paths:
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (UnicodeDecodeError, IsADirectoryError):
            continue  # a binary file (a figure)
        found += [f"{path.name}:{n}" for n, line in enumerate(lines, 1) if WORK_WORDS.search(line)]
    return found


def test_the_project_speaks_of_itself_alone(tmp_path):
    """No tracked file speaks of the team's work, only of the project (a library name that
    holds one of the words, as subprocess's flag for a new process group does, is not one)."""
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    assert work_mentions([ROOT / p for p in tracked]) == []
    (tmp_path / "a.md").write_text(f"fixed in {WORK[0]} 5\nsee {WORK[1]} 27\n"
                                   f"start_new_{WORK[0]}=True\n")
    assert work_mentions([tmp_path / "a.md"]) == ["a.md:1", "a.md:2"]


def test_every_mutation_still_applies():
    """Each mutation of tests/mutations.py finds its text in its file (a stale one would
    mutate nothing and pass unseen)."""
    stale = [m.name for m in MUTATIONS if m.old not in (ROOT / m.path).read_text()]
    assert stale == []
