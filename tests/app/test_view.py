"""`bnet view`: the page it writes, opened in a real headless browser (Debian's chromium
driven by Playwright; never a downloaded browser), and `--serve`."""

from __future__ import annotations

import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import cv2
import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
GOLDEN = Path(__file__).parents[1] / "golden" / "view" / "errand-8s.png"
SHOT_AT = 8.0  # s: the robot on its way to the desk
# Mean absolute difference (0-255) and share of pixels off by more than 48 the screenshot
# may show against its golden image (fonts' antialiasing, JPEG decoding).
MEAN_TOLERANCE = 2.0
PIXEL_TOLERANCE = 0.01


def _browser_or_skip() -> None:
    missing = [
        what
        for what, present in (
            (CHROMIUM, Path(CHROMIUM).is_file()),
            ("playwright", _importable("playwright")),
        )
        if not present
    ]
    if not missing:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI must have the browser test's tools; missing: {', '.join(missing)}")
    pytest.skip(f"no headless browser here ({', '.join(missing)} missing; .ci/run installs it)")


def _importable(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


@pytest.fixture(scope="module")
def view(full_run: Path, run_bnet) -> Path:
    result = run_bnet("view", str(full_run))
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert "wrote" in result.stderr and "camera frames" in result.stderr
    return full_run / "view.html"


@pytest.fixture(scope="module")
def page(view: Path):
    _browser_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        tab = browser.new_page(viewport={"width": 1280, "height": 1000})
        problems: list[str] = []
        tab.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
        tab.on("pageerror", lambda error: problems.append(str(error)))
        tab.on("request", lambda r: None if r.url.startswith(("file:", "data:")) else
               problems.append(f"fetched {r.url}"))  # fmt: skip
        tab.goto(view.as_uri())
        tab.wait_for_function("window.bnetView !== undefined")
        tab.problems = problems  # type: ignore[attr-defined]
        yield tab
        browser.close()


def test_the_page_is_one_offline_file(view: Path) -> None:
    text = view.read_text()
    assert "<script src" not in text and "<link" not in text and "http://" not in text
    assert text.count("data:image/jpeg;base64,") >= 10
    assert view.stat().st_size < 10_000_000


def test_the_page_loads_without_console_errors(page) -> None:
    assert page.problems == []
    assert page.locator("#title").inner_text().startswith("Ann asks for a visit to the desk")


def _tf(full_run: Path) -> list[tuple[float, float, float]]:
    from bnet.app.view.recording import read_recording

    recording = read_recording(full_run / "run.mcap")
    poses = []
    for t, message in recording.topics["/tf"]:
        translation = message["transforms"][0]["translation"]
        poses.append((t, translation["x"], translation["y"]))
    return poses


def test_scrubbing_moves_the_robot_as_recorded(page, full_run: Path) -> None:
    poses = _tf(full_run)
    drawn = []
    for t in (2.0, 8.0, 14.0):
        page.locator("#time").fill(str(t))
        assert page.evaluate("window.bnetView.time()") == pytest.approx(t)
        expected = max((p for p in poses if p[0] <= t + 1e-9), key=lambda p: p[0])
        assert page.evaluate("window.bnetView.robotWorld()") == pytest.approx(
            list(expected[1:]), abs=1e-3
        )
        x, y = page.evaluate("window.bnetView.robotPixel()")
        # The robot is drawn there: its red is under the pixel.
        red = page.evaluate(
            f"Array.from(document.getElementById('map').getContext('2d')"
            f".getImageData({round(x)}, {round(y)}, 1, 1).data)"
        )
        assert red[0] > 180 and red[1] < 90 and red[2] < 90, red
        drawn.append((expected[1], expected[2], x, y))
    # Along the way to the desk (east, then south-east) the drawn robot moves right and down.
    for (wx0, wy0, px0, py0), (wx1, wy1, px1, py1) in itertools.pairwise(drawn):
        assert np.sign(px1 - px0) == np.sign(wx1 - wx0) != 0
        assert np.sign(py1 - py0) == -np.sign(wy1 - wy0)
    assert page.locator("#current").inner_text() == "T1"
    assert page.locator("#queue").inner_text() == "T0"


def test_the_play_button_advances_time(page) -> None:
    page.locator("#time").fill("0")
    page.locator("#play").click()
    page.wait_for_function("window.bnetView.time() > 1")
    page.locator("#play").click()
    stopped = page.evaluate("window.bnetView.time()")
    page.wait_for_timeout(200)
    assert page.evaluate("window.bnetView.time()") == stopped


def test_a_screenshot_matches_its_golden_image(page, update_golden: bool) -> None:
    page.locator("#time").fill(str(SHOT_AT))
    page.wait_for_timeout(200)  # the frame's JPEG decodes
    page.locator("#time").fill(str(SHOT_AT))
    shot = cv2.imdecode(np.frombuffer(page.screenshot(full_page=True), np.uint8), cv2.IMREAD_COLOR)
    if update_golden:
        GOLDEN.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(GOLDEN), shot)
        return
    assert GOLDEN.is_file(), f"no golden image; make it with pytest {__file__} --update-golden"
    golden = cv2.imread(str(GOLDEN), cv2.IMREAD_COLOR)
    hint = f"if the change is intended: pytest {__file__} --update-golden"
    assert shot.shape == golden.shape, f"{shot.shape} != {golden.shape}; {hint}"
    difference = np.abs(shot.astype(int) - golden.astype(int))
    mean, share = difference.mean(), (difference.max(axis=2) > 48).mean()
    assert mean < MEAN_TOLERANCE and share < PIXEL_TOLERANCE, f"{mean=:.2f} {share=:.4f}; {hint}"


def test_serve_serves_the_page_and_stops(view: Path) -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "bnet", "view", str(view.parent), "--serve"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        assert line.startswith("serving http://127.0.0.1:"), line
        url = line.split()[1]
        with urllib.request.urlopen(url, timeout=30) as response:
            assert response.status == 200
            assert b"bnetView" in response.read()
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=30)
    assert process.returncode == 0, stderr
    assert "Traceback" not in stderr


def test_view_of_a_folder_without_recording_says_what_to_do(tmp_path: Path, run_bnet) -> None:
    (tmp_path / "run.json").write_text(json.dumps({"title": "x"}))
    (tmp_path / "trace.jsonl").write_text("")
    result = run_bnet("view", str(tmp_path))
    assert result.returncode == 1
    assert "no recording" in result.stderr and "--record" in result.stderr
    assert "Traceback" not in result.stderr
    result = run_bnet("view", str(tmp_path / "nowhere"))
    assert result.returncode == 1 and "not a bnet run folder" in result.stderr


def test_a_recording_cut_short_is_viewed_up_to_its_last_whole_chunk(
    full_run: Path, tmp_path: Path, run_bnet
) -> None:
    for name in ("run.json", "trace.jsonl"):
        shutil.copy(full_run / name, tmp_path / name)
    whole = (full_run / "run.mcap").read_bytes()
    (tmp_path / "run.mcap").write_bytes(whole[: len(whole) * 2 // 3])  # killed mid-chunk
    result = run_bnet("view", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert "camera frames" in result.stderr and (tmp_path / "view.html").is_file()
    (tmp_path / "run.mcap").write_bytes(whole[:40])
    result = run_bnet("view", str(tmp_path))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "run.mcap" in result.stderr


def test_a_light_recording_views_with_boxes_and_no_frames(light_run: Path, run_bnet) -> None:
    result = run_bnet("view", str(light_run))
    assert result.returncode == 0, result.stderr
    assert "0 camera frames" in result.stderr
    text = (light_run / "view.html").read_text()
    assert "data:image/jpeg" not in text and '"recorded":false' in text
    assert '"detections":[[' in text  # the boxes by time, drawn on an empty frame


def test_view_never_replaces_a_page_it_did_not_write(
    full_run: Path, tmp_path: Path, run_bnet
) -> None:
    for name in ("run.json", "trace.jsonl", "run.mcap"):
        shutil.copy(full_run / name, tmp_path / name)
    (tmp_path / "view.html").write_text("<p>my notes</p>")
    result = run_bnet("view", str(tmp_path))
    assert result.returncode == 1 and "--force" in result.stderr
    assert (tmp_path / "view.html").read_text() == "<p>my notes</p>"
    assert run_bnet("view", str(tmp_path), "--force").returncode == 0
    assert run_bnet("view", str(tmp_path)).returncode == 0  # its own page: rewritten
