"""The Python examples of README.md and python/README.md run as written
(from the repository's root, where their paths point)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def blocks(path: Path):
    return re.findall(r"```python\n(.*?)```", path.read_text(), re.S)


@pytest.mark.parametrize("readme", ["README.md", "python/README.md"])
def test_the_readme_s_python_runs(readme, tmp_path, monkeypatch):
    found = blocks(ROOT / readme)
    assert found, "no python block in %s" % readme
    # The examples name the bundled specs by their path from the root.
    shutil.copytree(ROOT / "constraints", tmp_path / "constraints")
    monkeypatch.chdir(tmp_path)
    for code in found:
        exec(compile(code, readme, "exec"), {"__name__": "__readme__"})


def test_the_python_section_gives_exactly_the_two_commands():
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## From Python"):]
    section = section[: section.index("\n## ", 3)]
    commands = re.findall(r"```sh\n(.*?)```", section, re.S)
    assert commands == ["pip install ./python\npython -m pytest python/tests\n"]
