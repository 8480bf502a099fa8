"""`view.html`: one self-contained page (its script, style and camera frames inline) that
replays a recorded run offline in any browser."""

from __future__ import annotations

import html
import json
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

from bnet.common.errors import BnetError

from .data import view_data

VIEW = "view.html"
GENERATOR = '<meta name="generator" content="bnet view">'


@dataclass(frozen=True)
class WrittenView:
    path: Path
    size: int
    """bytes"""
    frames: int
    """camera frames embedded"""


def _asset(name: str) -> str:
    return (files("bnet.app.view") / "assets" / name).read_text(encoding="utf-8")


def render_view(data: dict[str, object]) -> str:
    # "</" inside the JSON would end its <script> element early.
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    page = _asset("view.html")
    for placeholder, text in (
        ("__TITLE__", html.escape(str(data.get("title", "bnet run")))),
        ("__CSS__", _asset("view.css")),
        ("__JS__", _asset("view.js")),
        ("__DATA__", payload),
    ):
        page = page.replace(placeholder, text, 1)
    return page


def write_view(folder: Path, *, force: bool = False) -> WrittenView:
    """Write FOLDER/view.html from the run's folder.  An earlier view.html is rewritten only
    when `bnet view` made it (or with `force`)."""
    data = view_data(folder)
    path = folder / VIEW
    if path.exists() and not force and not _made_here(path):
        raise BnetError(
            "a view.html that bnet view did not write is in the way",
            path=path,
            hint="move it, or pass --force to replace it",
        )
    text = render_view(data)
    path.write_text(text, encoding="utf-8")
    frames = data["frames"]
    assert isinstance(frames, list)
    return WrittenView(path, len(text.encode("utf-8")), len(frames))


def _made_here(path: Path) -> bool:
    try:
        with path.open(encoding="utf-8") as page:
            return GENERATOR in page.read(1024)
    except (OSError, UnicodeDecodeError):
        return False
