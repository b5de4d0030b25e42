"""The explorer dashboard end to end: Voilà serves it offline, Playwright moves a slider in Chromium.

Runs ``tools/app_e2e.py --offline`` (a private network namespace with loopback only): the dashboard must
render, a new drag torque typed into the slider's readout must reach the status line, and the figure must
change, with no JavaScript error.  The measured round trip is written to ``_build/app/e2e.json``.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.browser


def test_dashboard_slider_changes_figure_and_status():
    if shutil.which("unshare") is None:
        pytest.skip("unshare not available: cannot run the dashboard offline")
    from tools import browser

    try:
        browser.ensure_chromium()
    except browser.BrowserUnavailable as exc:
        pytest.fail(f"headless Chromium unavailable: {exc}", pytrace=False)
    proc = subprocess.run([sys.executable, str(REPO / "tools" / "app_e2e.py"), "--offline", "--drag", "0.05"],
                          capture_output=True, text=True, timeout=600, cwd=REPO)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    assert lines, f"no result (rc={proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    res = json.loads(lines[-1])
    out = REPO / "_build" / "app" / "e2e.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    assert res["ok"], res
    assert res["before"]["drag"] != res["after"]["drag"] and float(res["after"]["drag"]) == pytest.approx(0.05)
    assert res["image_changed"] and res["js_errors"] == []
    # a generous bound for a loaded 2-core machine; the measured value is reported in e2e.json
    assert res["seconds_round_trip"] < 10.0, res["seconds_round_trip"]
