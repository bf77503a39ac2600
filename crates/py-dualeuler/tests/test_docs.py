"""The docstring examples of the compiled module and the package run and pass."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

import dualeuler
import dualeuler._core
import dualeuler.fob

FINDER = doctest.DocTestFinder(exclude_empty=True)
MODULES = (dualeuler._core, dualeuler, dualeuler.fob)
TESTS = [t for m in MODULES for t in FINDER.find(m) if t.examples]


def test_public_items_have_examples() -> None:
    names = {t.name.rsplit(".", 1)[-1] for t in TESTS}
    for item in [
        "compose",
        "extract",
        "Extraction",
        "fit",
        "FitReport",
        "dual_euler_angles",
        "Records",
        "fob_decode",
        "fob_read_capture",
        "Flock",
        "Emulator",
        "fob",
        "dual_matrix",
        "rigid_motion",
        "screw_axis",
        "Dual",
        "sin_cos",
        "dualeuler",
    ]:
        assert item in names, f"{item} has no runnable example"


@pytest.mark.parametrize("test", TESTS, ids=[t.name for t in TESTS])
def test_docstring_example(test: doctest.DocTest) -> None:
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    result = runner.run(test, out=lambda s: None)  # report below instead of printing
    if result.failed:
        # rerun for the report
        report: list[str] = []
        doctest.DocTestRunner(optionflags=doctest.ELLIPSIS).run(test, out=report.append)
        pytest.fail("".join(report))
    assert result.attempted == len(test.examples)


READMES = [Path(__file__).parents[1] / "README.md", Path(__file__).parents[3] / "README.md"]


@pytest.mark.parametrize("readme", READMES, ids=["package", "project"])
def test_readme_example_runs(readme: Path) -> None:
    blocks = re.findall(r"```python\n(.*?)```", readme.read_text(encoding="utf-8"), flags=re.S)
    assert blocks, f"{readme} has no python example"
    for block in blocks:
        exec(compile(block, str(readme), "exec"), {})
