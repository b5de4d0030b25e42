#!/usr/bin/env python3
"""Vendor the book's JavaScript assets so the HTML renders without network.

The built book needs three things from a CDN by default: RequireJS and the
ipywidgets HTML manager (only on pages that embed widget state, via myst-nb's
``nb_ipywidgets_js``) and MathJax 3 (via Sphinx's ``mathjax_path``).  This
script fetches pinned versions with ``npm pack`` (npm registry only, into a
temporary directory, nothing is committed) and copies just the files the pages
use into ``dest`` (normally ``book/_static/vendor``, git-ignored)::

    .venv/bin/python tools/vendor_assets.py               # -> book/_static/vendor
    .venv/bin/python tools/vendor_assets.py DEST --force  # re-fetch
    .venv/bin/python tools/vendor_assets.py --print-config

Layout under ``dest`` (paths relative to ``_static`` are ``vendor/...``)::

    require.js                          requirejs 2.3.7
    html-manager/embed-amd.js           @jupyter-widgets/html-manager 1.0.6
    html-manager/<hash>.woff2           its Font Awesome 5 fonts (woff2 only)
    mathjax/tex-mml-chtml.js            mathjax 3.2.2, es5 combined component
    mathjax/output/chtml/fonts/woff-v2/ the CHTML TeX fonts it loads
    mathjax/input/tex/extensions/       TeX packages MathJax autoloads on demand
    mathjax/a11y/assistive-mml.js       loaded by the MathJax menu on demand
    .vendor-stamp.json                  versions + file list (idempotence)

``embed-amd.js`` is self-contained: it defines ``@jupyter-widgets/base``,
``/controls``, ``/html-manager`` and ``/html-manager/dist/libembed-amd`` as
named AMD modules and loads no webpack chunks (the ``*.embed.js`` chunks in the
package belong to the non-AMD ``embed.js``).  It fetches only its Font Awesome
fonts, relative to the RequireJS URL of ``libembed-amd`` -- see
``REQUIRE_CONFIG_JS``.  Third-party widget modules (not ``@jupyter-widgets/*``)
are still looked up on ``data-jupyter-widgets-cdn`` (jsdelivr), as with the
default myst-nb config, so online readers keep those working.

Importable: ``from tools.vendor_assets import vendor_assets``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_DEST = REPO_ROOT / "book" / "_static" / "vendor"
STAMP_NAME = ".vendor-stamp.json"
STAMP_FORMAT = 2  # bump when the selection of files below changes

WIDGETS_CDN = "https://cdn.jsdelivr.net/npm/"

# npm package -> (version, [(glob inside the tarball's package/ dir, destination dir under dest)])
PACKAGES: dict[str, tuple[str, list[tuple[str, str]]]] = {
    "requirejs": ("2.3.7", [("require.js", ".")]),
    "@jupyter-widgets/html-manager": (
        "1.0.6",
        [
            ("dist/embed-amd.js", "html-manager"),
            # Font Awesome 5 (icons of Button, ToggleButtons, Play ...).  The @font-face rules list
            # eot/woff2/woff/ttf/svg; every browser that can run MathJax 3 takes woff2 first.
            ("dist/*.woff2", "html-manager"),
        ],
    ),
    "mathjax": (
        "3.2.2",
        [
            ("es5/tex-mml-chtml.js", "mathjax"),
            ("es5/output/chtml/fonts/woff-v2/*.woff", "mathjax/output/chtml/fonts/woff-v2"),
            # Packages the autoload extension fetches when a formula uses e.g. \boldsymbol, \cancel,
            # \color, \ce.  all-packages.js (215 kB) is never autoloaded and is left out.
            ("es5/input/tex/extensions/*.js", "mathjax/input/tex/extensions"),
            ("es5/a11y/assistive-mml.js", "mathjax/a11y"),
        ],
    ),
}
EXCLUDE = {"mathjax/input/tex/extensions/all-packages.js"}

# embed-amd.js takes the URL of its Font Awesome files from RequireJS's URL of the module that
# bundles them (webpack publicPath = directory of module.uri).  Two of its named modules do:
# "@jupyter-widgets/html-manager" and "@jupyter-widgets/html-manager/dist/libembed-amd", which
# RequireJS maps to <page dir>/@jupyter-widgets/html-manager.js and .../dist/libembed-amd.js, so
# without a mapping the fonts are requested next to the page and 404 (online with the CDN default
# too).  This inline script, placed between require.js and embed-amd.js via nb_ipywidgets_js, maps
# both to vendor/html-manager/, computed from require.js's own URL so it works at any page depth.
# It only changes module.uri: the modules are defined inline and never fetched.
REQUIRE_CONFIG_JS = (
    "(function(){var s=document.querySelector('script[src*=\"vendor/require.js\"]');"
    "if(!s||!window.require)return;"
    "var d=s.src.replace(/require\\.js(\\?.*)?$/,'')+'html-manager/';"
    "window.require.config({paths:{'@jupyter-widgets/html-manager':d+'html-manager',"
    "'@jupyter-widgets/html-manager/dist':d.slice(0,-1)}});})();"
)


class VendorError(RuntimeError):
    """npm missing or failing, or a package not containing what we expect."""


def _wanted_versions() -> dict[str, str]:
    return {name: version for name, (version, _) in PACKAGES.items()}


def _read_stamp(dest: Path) -> dict | None:
    try:
        return json.loads((dest / STAMP_NAME).read_text())
    except (OSError, ValueError):
        return None


def is_current(dest: Path) -> bool:
    """True when dest holds the files of the pinned versions (stamp matches, files present)."""
    stamp = _read_stamp(dest)
    if not stamp or stamp.get("format") != STAMP_FORMAT or stamp.get("versions") != _wanted_versions():
        return False
    files = stamp.get("files") or []
    return bool(files) and all((dest / f).is_file() for f in files)


def _npm_pack(specs: list[str], workdir: Path) -> dict[str, Path]:
    npm = shutil.which("npm")
    if npm is None:
        raise VendorError("npm not found on PATH: install Node.js/npm (e.g. `apt-get install -y npm`) and retry")
    cmd = [npm, "pack", "--json", "--ignore-scripts", "--no-fund", "--no-audit", *specs]
    try:
        proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=600)
    except subprocess.TimeoutExpired as exc:
        raise VendorError(f"`{' '.join(cmd)}` timed out after {exc.timeout} s") from exc
    if proc.returncode != 0:
        raise VendorError(
            f"`{' '.join(cmd)}` failed (rc={proc.returncode}):\n{proc.stderr.strip() or proc.stdout.strip()}"
        )
    try:
        info = json.loads(proc.stdout)
        tarballs = {entry["name"]: workdir / entry["filename"] for entry in info}
    except (ValueError, KeyError, TypeError) as exc:
        raise VendorError(f"could not parse `npm pack --json` output:\n{proc.stdout[:2000]}") from exc
    for name, version in _wanted_versions().items():
        if name not in tarballs or not tarballs[name].is_file():
            raise VendorError(f"npm pack did not produce a tarball for {name}@{version}")
    return tarballs


def _extract(tarball: Path, into: Path) -> Path:
    into.mkdir(parents=True)
    with tarfile.open(tarball) as tf:
        tf.extractall(into, filter="data")
    pkg = into / "package"
    if not pkg.is_dir():
        raise VendorError(f"{tarball.name}: no package/ directory inside")
    return pkg


def _check_version(pkg: Path, name: str, version: str) -> None:
    meta = json.loads((pkg / "package.json").read_text())
    if meta.get("name") != name or meta.get("version") != version:
        raise VendorError(f"expected {name}@{version}, tarball has {meta.get('name')}@{meta.get('version')}")


def vendor_assets(dest: Path, force: bool = False, quiet: bool = False) -> None:
    """Fetch the pinned packages with npm and copy the needed files into ``dest``.

    Skips (no npm call) when ``dest`` already holds the pinned versions.  Raises
    VendorError when npm is missing or fails, or a package lacks an expected file.
    Refuses to overwrite a non-empty ``dest`` that this script did not create.
    """
    dest = Path(dest).resolve()
    say = (lambda *a: None) if quiet else (lambda *a: print(*a, file=sys.stderr))
    if not force and is_current(dest):
        say(f"vendor_assets: {dest} is up to date ({_fmt_versions()})")
        return
    if dest.exists() and any(dest.iterdir()) and _read_stamp(dest) is None:
        raise VendorError(f"{dest} exists, is not empty and has no {STAMP_NAME}: refusing to overwrite it")

    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="vendor-assets-") as tmp:
        tmp = Path(tmp)
        specs = [f"{name}@{version}" for name, version in _wanted_versions().items()]
        say(f"vendor_assets: npm pack {' '.join(specs)}")
        tarballs = _npm_pack(specs, tmp)

        stage = Path(tempfile.mkdtemp(prefix=".vendor-stage-", dir=dest.parent))
        try:
            files: list[str] = []
            for i, (name, (version, selection)) in enumerate(PACKAGES.items()):
                pkg = _extract(tarballs[name], tmp / f"x{i}")
                _check_version(pkg, name, version)
                for pattern, subdir in selection:
                    matches = sorted(p for p in pkg.glob(pattern) if p.is_file())
                    if not matches:
                        raise VendorError(f"{name}@{version}: nothing matches {pattern!r}")
                    for src in matches:
                        rel = (Path(subdir) / src.name).as_posix()
                        if rel in EXCLUDE:
                            continue
                        (stage / subdir).mkdir(parents=True, exist_ok=True)
                        shutil.copyfile(src, stage / rel)
                        files.append(rel)
            stamp = {"format": STAMP_FORMAT, "versions": _wanted_versions(), "files": sorted(files)}
            (stage / STAMP_NAME).write_text(json.dumps(stamp, indent=1) + "\n")
            if dest.exists():
                shutil.rmtree(dest)
            stage.rename(dest)
        finally:
            if stage.exists():
                shutil.rmtree(stage)
    total = sum((dest / f).stat().st_size for f in files)
    say(f"vendor_assets: wrote {len(files)} files, {total / 1e6:.2f} MB, to {dest}")


def _fmt_versions() -> str:
    return ", ".join(f"{n}@{v}" for n, v in _wanted_versions().items())


def sphinx_config() -> dict:
    """The Sphinx options that make the book use the vendored files (paths relative to _static)."""
    return {
        "mathjax_path": "vendor/mathjax/tex-mml-chtml.js",
        "nb_ipywidgets_js": {
            "vendor/require.js": {},
            # inline script, see REQUIRE_CONFIG_JS; the key only has to be unique
            "": {"body": REQUIRE_CONFIG_JS},
            "vendor/html-manager/embed-amd.js": {"data-jupyter-widgets-cdn": WIDGETS_CDN},
        },
    }


def config_snippet(static_dir: str = "book/_static") -> str:
    """YAML to merge into _config.yml (html_static_path is relative to the repo root)."""
    cfg = sphinx_config()
    body = json.dumps(REQUIRE_CONFIG_JS)
    return (
        "sphinx:\n"
        "  config:\n"
        f'    html_static_path: ["{static_dir}"]\n'
        f'    mathjax_path: "{cfg["mathjax_path"]}"\n'
        "    nb_ipywidgets_js:\n"
        '      "vendor/require.js": {}\n'
        f'      "": {{"body": {body}}}\n'
        f'      "vendor/html-manager/embed-amd.js": {{"data-jupyter-widgets-cdn": "{WIDGETS_CDN}"}}\n'
        f'# and add "{static_dir}" to exclude_patterns\n'
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dest", nargs="?", type=Path, default=DEFAULT_DEST, help=f"default: {DEFAULT_DEST}")
    ap.add_argument("--force", action="store_true", help="re-fetch even if the stamp matches")
    ap.add_argument("--print-config", action="store_true", help="only print the _config.yml snippet")
    args = ap.parse_args(argv)
    if not args.print_config:
        try:
            vendor_assets(args.dest, force=args.force)
        except VendorError as exc:
            print(f"vendor_assets: error: {exc}", file=sys.stderr)
            return 1
    print(config_snippet())
    return 0


if __name__ == "__main__":
    sys.exit(main())
