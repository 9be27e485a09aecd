"""The import rule of docs/architecture.md: each wing of the package imports only the wings
below it, read from the source (every `import` and `from ... import`, at any depth)."""

import ast
from pathlib import Path

import frog_env

PACKAGE = Path(frog_env.__file__).parent
# The public face (config has a wing of its own: the torch twin may use it alone).
FACE = {"model", "strokes", "objectives", "io", "progress", "__init__"}
WINGS = {"config", "compile", "physics", "kernel", "env", "research", "torch_model", "agents"}
# wing -> the wings it may import (its own included).
ALLOWED = {
    "config": {"config"},
    "compile": {"compile"},
    "physics": {"physics"},
    "kernel": {"kernel", "compile", "physics"},
    "face": {"face", "config", "kernel", "physics", "compile"},
    "env": {"env", "face", "config", "compile", "torch_model"},  # torch_model: env.tensor only
    "torch_model": {"torch_model", "config"},
    "research": {"research", "face", "config", "torch_model"},
    "agents": {"agents", "face", "config", "env", "research"},
    "cli": {"cli", "face", "config", "compile", "env", "research", "agents"},
}


def wing(module: str) -> str:
    """The wing of a module of the package (`frog_env.kernel.peaks` -> kernel)."""
    parts = module.split(".")
    if len(parts) == 1 or parts[1] in FACE:
        return "face"
    return parts[1] if parts[1] in WINGS | {"cli"} else f"unknown ({module})"


def imported_modules(source: str, module: str) -> list[tuple[int, str]]:
    """(line, module) of every import of the package in `source`, the text of `module`
    (`frog_env.kernel.peaks`, or `frog_env.kernel` for its __init__); relative imports
    resolved, and a name imported from a package counted as its submodule where it is one."""
    is_package = PACKAGE.parent.joinpath(*module.split(".")).is_dir()
    here = module.split(".") if is_package else module.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("frog_env")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("frog_env"):
                continue
            for alias in node.names:
                sub = PACKAGE.parent.joinpath(*f"{target}.{alias.name}".split("."))
                is_module = sub.is_dir() or sub.with_suffix(".py").exists()
                out.append((node.lineno, f"{target}.{alias.name}" if is_module else target))
    return out


def breaches(source: str, module: str) -> list[str]:
    return [
        f"{module}:{line} ({wing(module)}) imports {target}"
        for line, target in imported_modules(source, module)
        if wing(target) not in ALLOWED[wing(module)]
    ]


def test_each_wing_imports_only_the_wings_below_it():
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        module = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        found += breaches(path.read_text(), module.removesuffix(".__init__"))
    assert not found, "\n".join(found)


def test_the_rule_sees_a_breach_of_each_kind():
    """The check itself: an upward import, relative or absolute, at the top or inside a
    function, is caught; the allowed ones are not."""
    assert breaches("from ..env import rules\n", "frog_env.kernel.integrator") == [
        "frog_env.kernel.integrator:1 (kernel) imports frog_env.env.rules"
    ]
    assert breaches("def f():\n    import frog_env.agents.train\n", "frog_env.model")
    assert breaches("from frog_env import model\n", "frog_env.torch_model.model")
    assert breaches("from .. import cli\n", "frog_env.research.reproduce")
    assert not breaches("from ..config import load_config\n", "frog_env.torch_model.model")
    assert not breaches("from . import fields\nfrom ..physics import leg\n", "frog_env.kernel.work")
