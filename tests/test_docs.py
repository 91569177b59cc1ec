"""The documentation says what the code does."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cellact.design import FlexureHinge, LumpedUnit, PZTStack, RhombusLayer
from cellact.design.chain import Chain
from cellact.design.drive import Damping, Drive
from cellact.design.fields import specs
from cellact.design.load import ChainLoad, FlappingWingLoad, MassLoad, SpringLoad
from cellact.design.servo import Servo

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("cls", [PZTStack, LumpedUnit, RhombusLayer, FlexureHinge, Chain,
                                 Drive, Damping, FlappingWingLoad, MassLoad, SpringLoad,
                                 ChainLoad, Servo])
def test_every_key_is_documented(cls):
    text = (ROOT / "docs" / "design-file.md").read_text()
    keys = list(specs(cls)) + list(getattr(cls, "alternate", {}).get("keys", {}))
    missing = [k for k in keys if f"`{k}`" not in text]
    assert not missing, f"docs/design-file.md lacks {missing}"


def test_readme_opens_with_the_two_commands():
    text = (ROOT / "README.md").read_text()
    first_block = re.search(r"```sh\n(.*?)```", text, re.S).group(1)
    commands = [line.split("#")[0].strip() for line in first_block.strip().splitlines()]
    assert commands == ["make demo", "make test"]


def test_readme_python_example_runs(capsys):
    text = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    assert len(code.strip().splitlines()) == 5
    exec(compile(code, "README.md", "exec"), {})
    assert "free displacement" in capsys.readouterr().out
