"""The meshcat viewer: a self-contained HTML export that headless Chromium draws, animates and
loads without a single network request."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from passive_arm import REST_TO_REST, load_arm
from passive_arm.exceptions import ViewerUnavailableError
from passive_arm.viewer import ArmViewer, plan_motion_of

CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--window-size=800,600",
)  # fmt: skip


def _chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        message = "headless Chromium is needed: apt-get install chromium"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    return found


def _render(page: Path, budget_ms: int, folder: Path) -> tuple[np.ndarray, list[str]]:
    """Screenshot of ``page`` after ``budget_ms`` of virtual time; the URLs the page requested."""
    shot, log = folder / f"{page.stem}-{budget_ms}.png", folder / f"{page.stem}-{budget_ms}.json"
    command = [_chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={folder / f'profile-{budget_ms}'}"]
    command += [f"--virtual-time-budget={budget_ms}", f"--screenshot={shot}"]
    command += [f"--log-net-log={log}", page.as_uri()]
    subprocess.run(command, capture_output=True, timeout=120, check=True)
    events = json.loads(log.read_text())
    names = {v: k for k, v in events["constants"]["logEventTypes"].items()}
    # the browser's own background requests carry no origin; a page's carry its (opaque) origin
    requested = [
        e["params"]["url"]
        for e in events["events"]
        if names.get(e["type"]) == "URL_REQUEST_START_JOB"
        and "url" in e.get("params", {})
        and e["params"].get("initiator") != "not an origin"
        and not e["params"]["url"].startswith(("file:", "data:", "blob:"))
    ]
    return np.asarray(Image.open(shot).convert("RGB"), dtype=float), requested


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    folder = tmp_path_factory.mktemp("scene")
    arm = load_arm("rrr")
    plan = REST_TO_REST.plan(arm)
    with ArmViewer(arm) as viewer:
        viewer.animate(plan_motion_of(plan.sample(plan.times(301))))
        scene = viewer.save_html(folder / "scene.html")
        viewer.set_visuals(False)
        empty = viewer.save_html(folder / "empty.html")
    return folder, scene, empty


def test_export_is_self_contained(pages) -> None:
    _, scene, _ = pages
    html = scene.read_text()
    assert len(html) > 100_000  # meshcat's viewer script is inside
    assert not re.findall(r"""(?:src|href)\s*=\s*["']https?:""", html)


def test_browser_draws_and_animates_the_arm_offline(pages) -> None:
    folder, scene, empty = pages
    early, requests_early = _render(scene, 500, folder)
    late, requests_late = _render(scene, 6000, folder)
    background, _ = _render(empty, 500, folder)
    assert requests_early == [] and requests_late == []
    drawn = np.abs(early - background).max(axis=2) > 30
    moved = np.abs(early - late).max(axis=2) > 30
    print(f"drawn {drawn.mean():.4f}, moved {moved.mean():.4f}")
    assert drawn.mean() > 0.002, "the arm is not drawn"
    assert moved.mean() > 0.001, "the arm does not move between t = 0.5 s and t = 6 s"


def test_the_network_check_can_fail(tmp_path: Path) -> None:
    page = tmp_path / "leaky.html"
    page.write_text('<html><body><img src="http://127.0.0.1:9/pixel.png"></body></html>')
    _, requested = _render(page, 500, tmp_path)
    assert requested == ["http://127.0.0.1:9/pixel.png"]


def test_missing_meshcat_gives_the_install_hint(monkeypatch, rrr) -> None:
    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(ViewerUnavailableError, match="pip install meshcat"):
        ArmViewer(rrr)


def test_viewer_leaves_out_missing_meshes(tmp_path: Path) -> None:
    text = (Path(__file__).parents[1] / "urdf" / "rrr.urdf").read_text()
    text = text.replace(
        '<geometry><sphere radius="0.05"/></geometry>',
        '<geometry><mesh filename="package://nowhere/knob.stl"/></geometry>',
    )
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    with ArmViewer(load_arm(path)) as viewer:
        assert viewer.missing == ("link3: package://nowhere/knob.stl",)
        viewer.show(np.zeros(3))
        assert viewer.url in viewer.live_in_notebook().data  # the live viewer's iframe
