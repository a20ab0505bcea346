"""Where every benchmark writes: NAME.json, NAME.md and NAME.png in its output folder."""
from __future__ import annotations

import json
from pathlib import Path

from drill_twin.errors import InputError


def output_folder(path) -> Path:
    """The --out folder, created if needed; a one-line error when it cannot be."""
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot create the folder ({exc.strerror})") from None
    return out


def write_report(out: Path, name: str, result: dict, markdown, plot) -> None:
    """Write the result as JSON, its Markdown and its plot, and print the Markdown."""
    (out / f"{name}.json").write_text(json.dumps(result, indent=2) + "\n")
    text = markdown(result)
    (out / f"{name}.md").write_text(text)
    plot(result, out / f"{name}.png")
    print(text)
    print(f"wrote {out / (name + '.json')}, {out / (name + '.md')}, {out / (name + '.png')}")
