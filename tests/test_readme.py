"""The README is a manual: short enough to read, its performance table the benchmark's (never hand-edited), and
what it names exists (scenarios, figures, verbs)."""

import json
import os
import re
import shutil

import pytest

from transient.cli import build_parser, main
from transient.studies.bench import README_BEGIN, README_END, performance_table

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
README = os.path.join(ROOT, "README.md")
BENCH = os.path.join(ROOT, "outputs", "bench", "bench.json")


def _text() -> str:
    with open(README) as f:
        return f.read()


def test_the_readme_is_at_most_450_lines():
    assert _text().count("\n") <= 450


def test_the_performance_table_is_the_one_the_benchmark_writes_from_its_json():
    text = _text()
    block = text.split(README_BEGIN, 1)[1].split(README_END, 1)[0]
    with open(BENCH) as f:
        assert block == "\n" + performance_table(json.load(f))


def test_what_the_readme_names_exists():
    text = _text()
    for name in os.listdir(os.path.join(ROOT, "scenarios")):
        assert name in text, f"scenarios/{name} is not in the README"
    for path in re.findall(r"\]\((outputs/[^)]+\.png)\)", text):
        assert os.path.exists(os.path.join(ROOT, path)), path
    verbs = set(build_parser()._subparsers._group_actions[0].choices)
    named = set(re.findall(r"`transient (\w+)", text))
    assert named <= verbs, named - verbs
    assert verbs <= named, f"verbs the README does not show: {verbs - named}"


def test_bench_from_json_rewrites_the_readme_block_and_refuses_a_file_without_one(tmp_path, capsys):
    copy = tmp_path / "README.md"
    text = _text()
    head, rest = text.split(README_BEGIN, 1)
    copy.write_text(head + README_BEGIN + "\nhand-edited\n" + README_END + rest.split(README_END, 1)[1])
    shutil.copy(BENCH, tmp_path / "bench.json")
    assert main(["bench", "--from-json", str(tmp_path / "bench.json"), "--readme", str(copy)]) == 0
    assert copy.read_text() == text
    assert (tmp_path / "performance.md").read_text() == performance_table(
        json.loads((tmp_path / "bench.json").read_text())
    )
    other = tmp_path / "other.md"
    other.write_text("no markers\n")
    assert main(["bench", "--from-json", str(tmp_path / "bench.json"), "--readme", str(other)]) == 2
    assert "--readme" in capsys.readouterr().err
    assert other.read_text() == "no markers\n"


@pytest.mark.parametrize("bad", ["docstrings", "help texts"])
def test_no_timings_in_docstrings_or_help_texts(bad):
    """Measurements belong to benchmarks/ and CHANGELOG.md: no "<number> s" or "ms"/"us" timing in the package's
    docstrings (module, class, function) or in the CLI's help texts."""
    import ast
    import pathlib

    timing = re.compile(r"(?<![\^\w.])\d+(\.\d+)?\s?(ms|us|s|seconds?|minutes?|hours?)\b(?![-/])")
    found = []
    if bad == "docstrings":
        for path in pathlib.Path(ROOT, "transient").rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                    doc = ast.get_docstring(node) or ""
                    found += [f"{path.name}: {m.group(0)}" for m in timing.finditer(doc)]
    else:
        parser = build_parser()
        for name, sub in parser._subparsers._group_actions[0].choices.items():
            texts = [sub.description or ""] + [a.help or "" for a in sub._actions]
            found += [f"{name}: {m.group(0)}" for t in texts for m in timing.finditer(t)]
    assert not found, found
