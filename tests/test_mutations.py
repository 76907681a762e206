"""The mutation check (validation/mutations.py) stays runnable: every mutation's and the
harness's edits find their target text in today's source, the number of times they say.

A refactor that moves the code a mutation edits makes that mutation an error when the
check runs (10-15 minutes, not part of the suite); this catches it in the fast loop
instead (the TDP mutation had gone stale that way when results.py's crossing search was
rewritten, unnoticed for two sessions).
"""
from __future__ import annotations

from pathlib import Path

import pytest

from validation.mutations import HARNESS, MUTATIONS

ROOT = Path(__file__).resolve().parents[1]
EDITS = [(m.name, e) for m in MUTATIONS for e in m.edits] + [("harness", e) for e in HARNESS]


@pytest.mark.parametrize("name, edit", EDITS, ids=[f"{n}:{e.path}" for n, e in EDITS])
def test_the_mutation_applies_to_the_source(name, edit):
    text = (ROOT / edit.path).read_text(encoding="utf-8")
    assert text.count(edit.old) == edit.count, (name, edit.path)
    assert edit.new != edit.old


def test_the_mutations_have_distinct_names():
    names = [m.name for m in MUTATIONS]
    assert len(names) == len(set(names))
