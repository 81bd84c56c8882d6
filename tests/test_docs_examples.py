"""The worked examples of ``docs/examples.md`` run as written, so the documentation cannot drift
from the code; each block checks its numbers against a closed form or physics (the static vehicle
stays where the truth says, the Earth round trip returns its latitude, gravity near 9.8 m/s²)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "examples.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", PAGE.read_text(encoding="utf-8"), flags=re.S | re.M)


def test_the_page_has_its_examples() -> None:
    assert len(BLOCKS) >= 4


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block-{i}" for i in range(len(BLOCKS))])
def test_example_runs(code: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(PAGE), "exec"), {"__name__": "docs_example"})


CONVENTIONS = PAGE.with_name("conventions.md")
CONVENTION_BLOCKS = re.findall(
    r"^```python\n(.*?)^```", CONVENTIONS.read_text(encoding="utf-8"), flags=re.S | re.M
)


def test_the_conventions_page_has_its_worked_example() -> None:
    # "A NED/FRD dataset into strapdown" (issue 13): a pyins-style start and FRD samples.
    assert any('body_axes="frd"' in block for block in CONVENTION_BLOCKS)


@pytest.mark.parametrize(
    "code", CONVENTION_BLOCKS, ids=[f"conventions-{i}" for i in range(len(CONVENTION_BLOCKS))]
)
def test_conventions_example_runs(
    code: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(CONVENTIONS), "exec"), {"__name__": "docs_example"})
