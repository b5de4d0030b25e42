"""Drive headless Chromium (Debian's ``chromium``) against built book pages, offline.

Every run uses a fresh ``--user-data-dir`` and, by default, a private network
namespace (``unshare --net``: only a down loopback exists), so a page can use
local files only -- exactly what an offline reader gets.  ``--virtual-time-budget``
lets deferred JavaScript (MathJax, the ipywidgets manager) finish before the DOM
is dumped or the screenshot taken.

    from tools.browser import ensure_chromium, dump_dom, screenshot, render
    ensure_chromium()                      # apt-get install -y chromium when missing
    html = dump_dom("_build/html/book/intro.html")
    screenshot("_build/html/book/intro.html", "/tmp/intro.png")
    dom, png, run = render("_build/html/book/intro.html", "/tmp/intro.png", log_files=True)  # one run

Command line: ``python tools/browser.py PAGE.html [OUT.png]`` prints the DOM (or
writes the PNG) and the console messages.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

#: flags of every run (jupyterbook.md section 6), plus a few that keep a headless run quiet and deterministic
BASE_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-extensions",
    "--disable-dev-shm-usage",
    "--mute-audio",
    "--hide-scrollbars",
    "--force-device-scale-factor=1",
)

DEFAULT_BUDGET_MS = 5000
DEFAULT_WINDOW = (1024, 1280)
DEFAULT_TIMEOUT_S = 120

# --enable-logging=stderr: `[pid:tid:time:INFO:CONSOLE:12] "msg", source: file:///... (12)` (older: CONSOLE(12)])
_CONSOLE_RE = re.compile(r'CONSOLE[:(]\d+\)?\] "(?P<msg>.*)", source: (?P<src>\S*) \((?P<line>\d+)\)')
# --v=1: every file:// load is logged as `FileURLLoader::Start: file:///...`
_FILE_LOAD_RE = re.compile(r"FileURLLoader::Start: (?P<url>file://\S+)")


class BrowserUnavailable(RuntimeError):
    """Chromium is missing and could not be installed, or cannot run offline here."""


class NetworkIsolationUnavailable(BrowserUnavailable):
    """``unshare --net`` does not work here (no util-linux, or no permission for namespaces)."""


class BrowserError(RuntimeError):
    """Chromium ran but failed (non-zero exit, timeout, no output)."""


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome binary on PATH (``$CHROMIUM`` wins), or None."""
    env = os.environ.get("CHROMIUM")
    if env:
        return shutil.which(env) or (env if Path(env).is_file() else None)
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


@functools.lru_cache(maxsize=1)
def ensure_chromium() -> str:
    """Return the Chromium binary, installing Debian's ``chromium`` with apt-get when missing.

    Raises BrowserUnavailable with the apt output when that is impossible (not root, no apt, offline...).
    """
    path = find_chromium()
    if path:
        return path
    apt = shutil.which("apt-get")
    if apt is None:
        raise BrowserUnavailable("chromium is not installed and apt-get is not available to install it")
    if os.geteuid() != 0:
        raise BrowserUnavailable(
            "chromium is not installed; run as root: apt-get update && apt-get install -y chromium"
        )
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for cmd in ([apt, "update", "-q"], [apt, "install", "-y", "-q", "chromium"]):
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900)
        except subprocess.TimeoutExpired as exc:
            raise BrowserUnavailable(f"`{' '.join(cmd)}` timed out after {exc.timeout} s") from exc
        if proc.returncode != 0:
            tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-15:])
            raise BrowserUnavailable(f"`{' '.join(cmd)}` failed (rc={proc.returncode}):\n{tail}")
    path = find_chromium()
    if not path:
        raise BrowserUnavailable("apt-get install chromium succeeded but no chromium binary is on PATH")
    return path


@functools.lru_cache(maxsize=1)
def netless_prefix() -> tuple[str, ...]:
    """Command prefix that runs a program without network: ``unshare --net`` (or a user namespace).

    Raises NetworkIsolationUnavailable with the reason when neither works.
    """
    unshare = shutil.which("unshare")
    if unshare is None:
        raise NetworkIsolationUnavailable("`unshare` (util-linux) not found: cannot run Chromium without network")
    errors = []
    for prefix in ((unshare, "--net"), (unshare, "--net", "--map-root-user")):
        try:
            proc = subprocess.run([*prefix, "true"], capture_output=True, text=True, timeout=30)
        except (OSError, subprocess.TimeoutExpired) as exc:
            errors.append(f"{' '.join(prefix)}: {exc}")
            continue
        if proc.returncode == 0:
            return prefix
        errors.append(f"{' '.join(prefix)}: rc={proc.returncode} {proc.stderr.strip()}")
    raise NetworkIsolationUnavailable("cannot create a network namespace: " + "; ".join(errors))


@dataclasses.dataclass
class PageRun:
    """Result of one Chromium run."""

    url: str
    returncode: int
    stdout: str
    stderr: str
    seconds: float

    @property
    def console(self) -> list[str]:
        """Console messages of the page (needs ``log_console=True``), as "msg (source:line)"."""
        return [f"{m['msg']} ({m['src']}:{m['line']})" for m in _CONSOLE_RE.finditer(self.stderr)]

    @property
    def loaded_files(self) -> list[Path]:
        """Local files the page requested (needs ``log_files=True``), query strings stripped, in order."""
        from urllib.parse import unquote, urlsplit

        seen: dict[Path, None] = {}
        for m in _FILE_LOAD_RE.finditer(self.stderr):
            seen[Path(unquote(urlsplit(m["url"]).path))] = None
        return list(seen)


def _url(page: str | os.PathLike) -> str:
    s = os.fspath(page)
    if re.match(r"^[a-z][a-z0-9+.-]*://", s):
        return s
    p = Path(s).resolve()
    if not p.is_file():
        raise FileNotFoundError(p)
    return p.as_uri()


def run_chromium(
    page: str | os.PathLike,
    args: list[str] | tuple[str, ...] = (),
    *,
    offline: bool = True,
    budget_ms: int = DEFAULT_BUDGET_MS,
    window: tuple[int, int] = DEFAULT_WINDOW,
    timeout: float = DEFAULT_TIMEOUT_S,
    log_console: bool = False,
    log_files: bool = False,
) -> PageRun:
    """Run headless Chromium once on ``page`` (a file path or URL) with extra ``args``.

    ``offline=True`` (default) runs it inside ``unshare --net``; raises NetworkIsolationUnavailable
    if that is impossible.  ``log_console`` / ``log_files`` make Chromium log the page's console
    messages / every file:// load to stderr (see PageRun.console / .loaded_files).
    Raises BrowserError on timeout.
    """
    exe = ensure_chromium()
    prefix = netless_prefix() if offline else ()
    url = _url(page)
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    cmd = [
        *prefix,
        exe,
        *BASE_FLAGS,
        f"--user-data-dir={profile}",
        f"--window-size={window[0]},{window[1]}",
        f"--virtual-time-budget={int(budget_ms)}",
        *(["--enable-logging=stderr", f"--v={1 if log_files else 0}"] if (log_console or log_files) else []),
        *args,
        url,
    ]
    t0 = time.monotonic()
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
        start_new_session=True,  # own process group: a timeout kills Chromium and all its helpers
    )
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise BrowserError(f"chromium timed out after {timeout} s on {url}") from exc
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    return PageRun(url, proc.returncode, out, err, time.monotonic() - t0)


def dump_dom(html_file: str | os.PathLike, **kw) -> str:
    """The page's DOM serialised after its JavaScript ran (``--dump-dom``)."""
    run = run_chromium(html_file, ["--dump-dom"], **kw)
    if run.returncode != 0 or not run.stdout.strip():
        raise BrowserError(f"--dump-dom failed on {run.url} (rc={run.returncode}):\n{_tail(run.stderr)}")
    return run.stdout


def screenshot(html_file: str | os.PathLike, png: str | os.PathLike, **kw) -> Path:
    """Write a PNG of the first ``window`` pixels of the page after its JavaScript ran."""
    png = Path(png).resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    png.unlink(missing_ok=True)
    run = run_chromium(html_file, [f"--screenshot={png}"], **kw)
    if run.returncode != 0 or not png.is_file() or png.stat().st_size == 0:
        raise BrowserError(f"--screenshot failed on {run.url} (rc={run.returncode}):\n{_tail(run.stderr)}")
    return png


def render(
    html_file: str | os.PathLike, png: str | os.PathLike | None = None, **kw
) -> tuple[str, Path | None, PageRun]:
    """DOM after JavaScript and (optionally) a screenshot from ONE Chromium run.

    Chromium's headless mode handles ``--dump-dom`` and ``--screenshot`` together; if a build of it
    does not (no PNG written), the screenshot is retried in a second run.
    """
    args = ["--dump-dom"]
    if png is not None:
        png = Path(png).resolve()
        png.parent.mkdir(parents=True, exist_ok=True)
        png.unlink(missing_ok=True)
        args.append(f"--screenshot={png}")
    run = run_chromium(html_file, args, **kw)
    if run.returncode != 0 or not run.stdout.strip():
        raise BrowserError(f"--dump-dom failed on {run.url} (rc={run.returncode}):\n{_tail(run.stderr)}")
    if png is not None and (not png.is_file() or png.stat().st_size == 0):
        screenshot(html_file, png, **kw)
    return run.stdout, png, run


def _tail(text: str, n: int = 20) -> str:
    return "\n".join(text.strip().splitlines()[-n:])


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description="Dump the DOM of (or screenshot) a page with offline headless Chromium")
    ap.add_argument("page")
    ap.add_argument("png", nargs="?", help="write a screenshot here instead of printing the DOM")
    ap.add_argument("--online", action="store_true", help="do not isolate the network")
    ap.add_argument("--files", action="store_true", help="also list the local files the page loaded")
    ap.add_argument("--budget", type=int, default=DEFAULT_BUDGET_MS, help="virtual time budget, ms")
    args = ap.parse_args(argv)
    kw = dict(offline=not args.online, budget_ms=args.budget, log_console=True, log_files=args.files)
    if args.png:
        run = run_chromium(args.page, [f"--screenshot={Path(args.png).resolve()}"], **kw)
    else:
        run = run_chromium(args.page, ["--dump-dom"], **kw)
        sys.stdout.write(run.stdout)
    for line in run.console:
        print("console:", line, file=sys.stderr)
    for path in run.loaded_files:
        print("loaded:" if path.exists() else "MISSING:", path, file=sys.stderr)
    print(f"rc={run.returncode} in {run.seconds:.2f} s", file=sys.stderr)
    return run.returncode


if __name__ == "__main__":
    sys.exit(main())
