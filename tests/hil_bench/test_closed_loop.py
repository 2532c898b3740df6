"""The paper's case in closed loop: SIL (reference) and SIL-ST (ST on the soft-PLC).

Wind 20 kn, current 1.5 kn, Hs 6.2 m, Tp 10.4 s, all from 90° true on the
beam, with the steady (mean) wave drift the paper's loads are. The design
criteria of Section 5: position error at most Lpp/4 = 20.7 m and heading error
at most 15° after settling. SIL and SIL-ST agree on the mean and the maximum
position error within 10 %.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hil_bench.links import SilLink, SoftPlcLink
from hil_bench.runner import run
from hil_bench.scenario import load_scenario
from plc.softplc.task import TaskConfig
from plc.tags import load_tags
from vessel_model import load_vessel

PAPER_CASE = load_scenario(
    Path(__file__).resolve().parents[2] / "scenarios" / "paper_beam_sea.yaml"
).environment
"""The paper's Section 5 environment, as its scenario file gives it."""
LPP_M = 82.8
DURATION_S = 1800.0
SETTLE_S = 300.0


def _errors(link) -> tuple[np.ndarray, np.ndarray]:
    """Position error (m) and heading error (deg) of the true low-frequency pose, after settling."""
    vessel = load_vessel("psv", seed=1)
    vessel.set_environment(PAPER_CASE)
    rec: list[tuple[float, float, float, float]] = []
    run(vessel, link, load_tags(), DURATION_S, 0.05, (0.0, 0.0, 0.0),
        [lambda t, v, i, o: rec.append((t, v.eta[0], v.eta[1], v.eta[2]))])  # fmt: skip
    r = np.array(rec)
    after = r[:, 0] >= SETTLE_S
    pos = np.hypot(r[after, 1], r[after, 2])
    head = np.degrees(np.abs((r[after, 3] + math.pi) % (2 * math.pi) - math.pi))
    return pos, head


@pytest.fixture(scope="module")
def sil():
    return _errors(SilLink())


@pytest.fixture(scope="module")
def sil_st():
    return _errors(SoftPlcLink(load_tags(), TaskConfig(cycle_ms=50)))


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["sil", "sil_st"])
def test_paper_case_meets_the_design_criteria(mode, request):
    """Lpp/4 on position and 15° on heading, every step after settling."""
    pos, head = request.getfixturevalue(mode)
    assert pos.max() <= LPP_M / 4
    assert head.max() <= 15.0


def test_sil_and_sil_st_agree(sil, sil_st):
    """The ST on the soft-PLC behaves as the reference: mean and max error within 10 %."""
    assert sil_st[0].mean() == pytest.approx(sil[0].mean(), rel=0.10)
    assert sil_st[0].max() == pytest.approx(sil[0].max(), rel=0.10)
