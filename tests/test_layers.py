"""The architecture's one-way data flow (ARCHITECTURE.md): each layer imports only layers below it."""
import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "drill_twin"

# lowest first; a layer may import any layer before it in this list, never one after it
LAYERS = [
    {"errors"}, {"scene"}, {"well", "string"}, {"physics"}, {"models"}, {"solve"}, {"twin"},
    {"interfaces"}, {"bag"}, {"ensemble"}, {"live"}, {"opcua"}, {"ros"}, {"verify", "bench", "cli"},
]
RANK = {name: i for i, group in enumerate(LAYERS) for name in group}


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "drill_twin":
                yield from (f"drill_twin.{a.name}" for a in node.names)
            else:
                yield node.module


def _layer(path: Path) -> str:
    rel = path.relative_to(PACKAGE).parts
    return rel[0].removesuffix(".py")


def test_every_module_belongs_to_a_layer():
    for path in PACKAGE.rglob("*.py"):
        if path.parent == PACKAGE and path.name == "__init__.py":
            continue
        assert _layer(path) in RANK, f"{path} is in no layer of ARCHITECTURE.md"


def test_imports_go_only_downward():
    wrong = []
    for path in PACKAGE.rglob("*.py"):
        if path.parent == PACKAGE and path.name == "__init__.py":
            continue
        here = _layer(path)
        for module in _imports(path):
            parts = module.split(".")
            if parts[0] != "drill_twin" or len(parts) < 2:
                continue
            target = parts[1]
            if target != here and RANK[target] > RANK[here]:
                wrong.append(f"{path.relative_to(PACKAGE.parent)} ({here}) imports {module} ({target})")
    assert not wrong, "imports reaching up:\n" + "\n".join(wrong)
