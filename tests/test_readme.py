"""The README's promises: its code runs, its two set-up commands are the ones CI uses."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert len(blocks) >= 3
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})  # the tour's own asserts check the numbers


def test_exactly_two_setup_commands_and_ci_runs_the_test_one():
    commands = re.findall(r"```\n(pip install [^\n]*)\n```", README)
    assert commands == ['pip install . && jointdesign paper --out report',
                        'pip install ".[test]" && python -m pytest']
    assert commands[1] in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
