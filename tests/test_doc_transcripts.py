"""The headless transcripts the README and docs show as real output are what rankapp prints."""

from __future__ import annotations

import copy
import importlib.util
import sys
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location(
    "doc_transcripts", Path(__file__).with_name("doc_transcripts.py"))
assert _spec is not None and _spec.loader is not None
doc_transcripts = importlib.util.module_from_spec(_spec)
sys.modules["doc_transcripts"] = doc_transcripts  # its dataclasses look their module up
_spec.loader.exec_module(doc_transcripts)
_remap, mismatches = doc_transcripts._remap, doc_transcripts.mismatches
parse_block, transcripts = doc_transcripts.parse_block, doc_transcripts.transcripts

FOUND = transcripts()


def test_the_docs_have_transcripts() -> None:
    names = {t.path.name for t in FOUND}
    assert {"README.md", "sessions.md"} <= names


@pytest.mark.parametrize("t", FOUND, ids=lambda t: f"{t.path.name}:{t.span[0]}")
def test_transcript_matches_a_fresh_run(t, tmp_path: Path) -> None:
    bad = mismatches(t, tmp_path)
    assert not bad, "\n".join(bad) + "\nre-make them: python tests/doc_transcripts.py --update"


def test_a_changed_transcript_is_caught(tmp_path: Path) -> None:
    t = copy.deepcopy(next(t for t in FOUND if t.commands[0].input))
    shown = t.commands[0].output
    i = next(k for k, s in enumerate(shown) if '"type": "query"' in s)
    shown[i] = shown[i].replace("[", "[7, ", 1)  # a query the code does not show
    assert mismatches(t, tmp_path)


def test_update_keeps_each_input_lines_meaning() -> None:
    # 89 was shown second and 1276 first: the new query's second and first ids take their
    # places; 5 was never shown (a deliberate mistake) and stays
    assert _remap("89 1276 5", [1276, 89, 243], [10, 20, 30]) == "20 10 5"
    assert _remap("[243, 89, 1276]", [1276, 89, 243], [10, 20, 30]) == "[30, 20, 10]"
    assert _remap("favorite 243", [1276, 89, 243], [10, 20, 30]) == "favorite 30"


def test_only_headless_blocks_are_transcripts() -> None:
    assert parse_block("$ rankapp sessions list\nid  status\n") is None
    cmds = parse_block("$ printf 'a\\nb\\n' | rankapp run --headless --seed 3\n{}\n")
    assert cmds is not None and cmds[0].input == ["a", "b"] and cmds[0].output == ["{}"]
    assert cmds[0].render() == "$ printf 'a\\nb\\n' | rankapp run --headless --seed 3"
