"""The logs are bit for bit those of the implementation before the array frames.

``data/log_digests.json`` holds, per case (every ``scenarios/dp2/*.yaml`` on the softplc
target, and the paper's case on sil and softplc, each cut to 700 s), the SHA-256 of the
``log.csv`` that the previous implementation (dict frames by tag name) wrote, with the
wall-clock ``timing.*`` columns removed: the independent answer. Every column but those
must come out the same, to the last written digit. ``tests/support/logdigest.py`` runs
the cases and (with ``--write``, only on purpose) rewrites the file.
"""

from __future__ import annotations

import json

import pytest
from logdigest import DIGESTS, cases, run_case

EXPECTED = json.loads(DIGESTS.read_text(encoding="utf-8"))


def test_every_case_has_a_digest():
    assert sorted(EXPECTED) == sorted(cases())


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(cases()))
def test_log_is_the_previous_implementations(name, tmp_path):
    assert run_case(name, tmp_path) == EXPECTED[name]
