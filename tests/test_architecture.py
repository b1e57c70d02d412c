"""The stage packages import only what the README's architecture table allows (checked on the source, by AST)."""

import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent / "transient"

# package -> packages it may import (besides itself and the private helpers _jax and _lazy); README "Architecture"
ALLOWED = {
    "errors": set(),
    "process": {"errors"},
    "physics": {"errors"},
    "discretisation": {"physics", "errors"},
    "integration": {"errors", "io.recorders"},
    "models": {"physics", "discretisation", "integration", "errors"},
    "io": {"physics", "errors", "discretisation.grids", "integration.methods", "models.scenes"},
    "post": {"io", "physics", "errors", "discretisation", "models.steady"},
    "simulation": {"physics", "discretisation", "integration", "models", "io", "errors"},
    "sweeps": {"io", "simulation", "process", "errors"},
    "fitting": {"physics", "discretisation", "integration", "models", "io", "simulation", "errors"},
    "studies": {
        "physics",
        "discretisation",
        "integration",
        "models",
        "io",
        "post",
        "simulation",
        "sweeps",
        "process",
        "errors",
    },
    "report": {"physics", "integration.methods"},
    "cli": {
        "report",
        "physics",
        "discretisation",
        "integration",
        "models",
        "io",
        "post",
        "simulation",
        "studies",
        "sweeps",
        "fitting",
        "process",
        "errors",
    },
}
ALSO = {"physics/laws": {"discretisation"}}
ONLY = {
    "simulation/plans": {
        "physics",
        "discretisation.grids",
        "integration.options",
        "io",
        "models.choice",
        "models.scenes",
        "errors",
    }
}
"""Modules that may import less than their package: a run's plan is what `transient check` computes without JAX
(nothing of the run package beside it, no model but the choice and the scenes)."""
"""Subpackages that may import more than their package: a wall law owns its operators on the grids (built by the
discretisation, imported inside those methods only, so the laws load without JAX)."""
PRIVATE = {
    "_jax",
    "_keys",
    "_lazy",
    "_registry",
    "__version__",
    "defaults",
}  # defaults: every default number, defined once  # private helpers, and the version defined once at the root


def _imports(path: pathlib.Path):
    """Absolute dotted names (relative to the package root) of the package modules `path` imports."""
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        here = parts
    else:
        here = parts[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = here[: len(here) - (node.level - 1)] if node.level > 1 else here
            target = base + (node.module.split(".") if node.module else [])
            if node.module is None:
                for alias in node.names:
                    yield ".".join(target + [alias.name])
            else:
                yield ".".join(target)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("transient"):
            yield node.module.split(".", 1)[1] if "." in node.module else ""


def test_stage_imports_follow_the_table():
    bad = []
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        owner = rel.parts[0] if len(rel.parts) > 1 else rel.parts[0]
        if owner in PRIVATE or owner == "__init__":
            continue
        key = "/".join(rel.parts[:2])
        allowed = ONLY.get(key, ALLOWED[owner] | ALSO.get(key, set()))
        for name in _imports(path):
            inside = name.split(".")[0] == owner and (key not in ONLY or name == key.replace("/", "."))
            if not name or name.split(".")[0] in PRIVATE or inside:
                continue
            if not any(name == a or name.startswith(a + ".") for a in allowed):
                bad.append(f"{rel}: imports {name}")
    assert not bad, "\n".join(bad)
