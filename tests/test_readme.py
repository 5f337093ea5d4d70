"""The README's Python snippets run and print what their comments say; its two set-up commands
are the ones .ci/run and a newcomer use."""

import contextlib
import io
import re
from pathlib import Path

import pytest

README = (Path(__file__).parents[1] / "README.md").read_text()
SNIPPETS = re.findall(r"```python\n(.*?)```", README, re.S)


def expected_output(snippet):
    """What the ``print(...)  # <expected>`` lines of a snippet promise, in order."""
    return [line.split("#", 1)[1].strip().split(" (")[0]
            for line in snippet.splitlines() if line.startswith("print(") and "#" in line]


def test_there_are_snippets():
    assert len(SNIPPETS) >= 2 and all(expected_output(s) for s in SNIPPETS)


@pytest.mark.parametrize("snippet", SNIPPETS, ids=lambda s: s.splitlines()[0][:40])
def test_snippet_prints_what_it_says(snippet):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(snippet, "README.md", "exec"), {})
    assert out.getvalue().splitlines() == expected_output(snippet)


def test_the_two_setup_commands():
    commands = re.findall(r"```\n(python3 -m venv .*?)\n```", README)
    assert commands == [
        "python3 -m venv .venv && . .venv/bin/activate && pip install . && ris-cosim run ue1",
        'python3 -m venv .venv && . .venv/bin/activate && pip install ".[test]" && pytest']
    ci = (Path(__file__).parents[1] / ".ci" / "run").read_text()
    assert 'pip install --quiet ".[test]" && pytest' in ci
