"""End-to-end check of the rattle explorer dashboard: Voilà serves it, Playwright drives Chromium.

    python tools/app_e2e.py [--offline] [--drag 0.05]

Starts ``voila app/rattle_explorer.ipynb`` on a free loopback port, opens it in the system Chromium with
Playwright, waits for the first figure, sets the drag-torque slider to a new value through its readout
(as a reader types it), and measures the round trip until the status line reports the new value and the
figure has changed.  Prints one JSON object: ``ok``, ``seconds_first_render``, ``seconds_round_trip``,
status before/after, whether the image changed, and JavaScript errors.  ``--offline`` runs the whole
check in a private network namespace with only loopback up (``unshare --net``), as an offline reader.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
APP = REPO / "app" / "rattle_explorer.ipynb"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-dev-shm-usage"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_http(url: str, timeout: float) -> None:
    t_end = time.monotonic() + timeout
    while True:
        try:
            with urllib.request.urlopen(url, timeout=5) as r:
                if r.status == 200:
                    return
        except OSError:
            pass
        if time.monotonic() > t_end:
            raise TimeoutError(f"{url} did not answer within {timeout:.0f} s")
        time.sleep(0.3)


def run_check(drag: float, timeout: float) -> dict:
    """Serve the app, drive it, return the measurements."""
    from playwright.sync_api import sync_playwright

    sys.path.insert(0, str(REPO))
    from tools.browser import ensure_chromium

    chromium = ensure_chromium()
    port = free_port()
    voila = shutil.which("voila", path=str(Path(sys.executable).parent)) or "voila"
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["PYTHONPATH"] = str(REPO) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with tempfile.TemporaryDirectory(prefix="rattle-app-") as tmp:
        env["JUPYTER_RUNTIME_DIR"] = tmp  # kernel connection files: short private path
        log = Path(tmp) / "voila.log"
        with log.open("w") as fh:
            server = subprocess.Popen([voila, str(APP), f"--port={port}", "--no-browser", "--Voila.ip=127.0.0.1"],
                                      cwd=REPO, env=env, stdout=fh, stderr=subprocess.STDOUT)
        out: dict = {"port": port, "ok": False}
        try:
            url = f"http://127.0.0.1:{port}/"
            wait_http(url, timeout)
            errors: list[str] = []
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=chromium, headless=True, args=CHROMIUM_ARGS)
                page = browser.new_page(viewport={"width": 1280, "height": 1000})
                page.on("pageerror", lambda e: errors.append(str(e)))
                t0 = time.perf_counter()
                page.goto(url, timeout=timeout * 1000)
                status = page.wait_for_selector(".rattle-status", timeout=timeout * 1000)
                img = page.wait_for_selector("img", timeout=timeout * 1000)
                out["seconds_first_render"] = time.perf_counter() - t0
                before = {"drag": status.get_attribute("data-drag"), "e1": status.get_attribute("data-e1"),
                          "mode": status.get_attribute("data-mode")}
                src_before = img.get_attribute("src")
                # the drag slider: the slider whose description starts with "drag"
                slider = page.locator(".widget-slider", has_text="drag").first
                readout = slider.locator(".widget-readout")
                readout.click()
                page.keyboard.press("Control+A")
                page.keyboard.type(f"{drag:g}")
                t1 = time.perf_counter()
                page.keyboard.press("Enter")
                page.wait_for_function(
                    "v => { const s = document.querySelector('.rattle-status');"
                    " return s && Math.abs(parseFloat(s.dataset.drag) - v) < 1e-9; }",
                    arg=drag, timeout=timeout * 1000)
                out["seconds_round_trip"] = time.perf_counter() - t1
                status = page.query_selector(".rattle-status")
                after = {"drag": status.get_attribute("data-drag"), "e1": status.get_attribute("data-e1"),
                         "mode": status.get_attribute("data-mode")}
                src_after = page.query_selector("img").get_attribute("src")
                shot = REPO / "_build" / "app" / "dashboard.png"
                shot.parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(shot))
                browser.close()
            out.update(before=before, after=after, image_changed=src_after != src_before, js_errors=errors,
                       screenshot=str(shot))
            out["ok"] = bool(out["image_changed"] and after["drag"] is not None
                             and abs(float(after["drag"]) - drag) < 1e-9 and not errors)
        finally:
            server.terminate()
            try:
                server.wait(timeout=20)
            except subprocess.TimeoutExpired:
                server.kill()
            out["voila_log_tail"] = log.read_text()[-1500:] if not out.get("ok") else ""
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drag", type=float, default=0.05, help="new drag torque [N·m]")
    parser.add_argument("--timeout", type=float, default=180.0, help="per step [s]")
    parser.add_argument("--offline", action="store_true", help="run in a network namespace with loopback only")
    parser.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.offline and not args.inside:
        unshare = shutil.which("unshare")
        if unshare is None:
            print(json.dumps({"ok": False, "error": "unshare not found"}))
            return 1
        inner = [sys.executable, str(Path(__file__).resolve()), "--inside", "--drag", str(args.drag),
                 "--timeout", str(args.timeout)]
        script = "ip link set lo up 2>/dev/null || true; exec " + shlex.join(inner)  # paths may hold spaces
        return subprocess.run([unshare, "--net", "sh", "-c", script]).returncode
    res = run_check(args.drag, args.timeout)
    print(json.dumps(res))
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
