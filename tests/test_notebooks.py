"""The teaching notebooks (``notebooks/``): each runs from a clean kernel without error.

Every notebook is executed with nbclient in a fresh ``python3`` kernel, from the
``notebooks/`` directory (so relative paths work), with a timeout per cell; any cell that
raises fails its test. These runs are marked ``slow`` (about a minute for all six on two
cores); they run by default, ``-m "not slow"`` skips them. The notebooks are stored without outputs, ``notebooks/README.md``
lists them, and each ends with its exercises: those checks run on the stored files.
"""

import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS_DIR = Path(__file__).resolve().parent.parent / "notebooks"
NOTEBOOKS = sorted(NOTEBOOKS_DIR.glob("*.ipynb"))
CELL_TIMEOUT = 120
"""Seconds allowed per cell; each notebook as a whole is meant to run in well under a minute."""


def _read(path):
    return nbformat.read(path, as_version=4)


def test_notebooks_exist():
    assert NOTEBOOKS, f"no notebook found in {NOTEBOOKS_DIR}"


@pytest.mark.slow  # about 10-20 s per notebook, most of it starting the kernel and importing the library
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_from_a_clean_kernel(path):
    nb = _read(path)
    client = NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOKS_DIR)}})
    client.execute()  # raises CellExecutionError on the first cell that fails
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_stored_without_outputs(path):
    dirty = [i for i, c in enumerate(_read(path).cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"{path.name}: code cells {dirty} carry outputs; clear them before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_ends_with_two_or_three_exercises(path):
    last = _read(path).cells[-1]
    assert last.cell_type == "markdown" and re.search(r"^#+ Exercises", last.source, re.M), \
        f"{path.name} must end with an 'Exercises' section"
    section = last.source[re.search(r"^#+ Exercises", last.source, re.M).end():]
    n = len(re.findall(r"^\d+\. ", section, re.M))
    assert 2 <= n <= 3, f"{path.name} has {n} exercises"


def test_readme_lists_exactly_the_notebooks():
    readme = (NOTEBOOKS_DIR / "README.md").read_text()
    listed = set(re.findall(r"\(([^)\s]+\.ipynb)\)", readme))
    assert listed == {p.name for p in NOTEBOOKS}
