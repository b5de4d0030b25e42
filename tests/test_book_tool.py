"""tools/book.py's notebook runner: the kernels' environment, and a failing notebook named with its error."""

from __future__ import annotations

import os
import shutil

import nbformat
import pytest

from tools.book import REPO, execute_notebooks


def _notebook(path, code: str) -> None:
    nb = nbformat.v4.new_notebook()
    nb.metadata.update(kernelspec={"name": "python3", "language": "python", "display_name": "Python 3"},
                       language_info={"name": "python"})
    params = nbformat.v4.new_code_cell('mode = "full"\noutput_dir = None')
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params, nbformat.v4.new_code_cell(code)]
    nbformat.write(nb, path)


def test_one_worker_runs_every_notebook_reports_the_failing_one_and_passes_the_environment(tmp_path):
    folder = REPO / "_build" / f"book-tool-test-{os.getpid()}"
    folder.mkdir(parents=True, exist_ok=True)
    try:
        _notebook(folder / "bad.ipynb", 'raise ValueError("boom in a cell")')
        _notebook(folder / "good.ipynb", 'import os\nassert os.environ["RATTLE_PERTURB"] == "1e-12", os.environ\n'
                                         'assert mode == "ci"')
        names = [str((folder / n).relative_to(REPO)) for n in ("bad", "good")]
        with pytest.raises(SystemExit) as failed:
            execute_notebooks(names, "ci", tmp_path, None, jobs=1, extra_env={"RATTLE_PERTURB": "1e-12"},
                              quiet=True)
        report = str(failed.value)
        assert f"{names[0]}.ipynb failed" in report and "boom in a cell" in report
        assert "good.ipynb failed" not in report  # the worker went on to the next notebook, which passed
        assert (tmp_path / "good" / "timing.json").is_file()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
