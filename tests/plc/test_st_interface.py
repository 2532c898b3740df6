"""The ST sources and the files that describe them agree."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hil_bench.links import SoftPlcLink
from plc.reference import Regulator
from plc.tags import check_against_program, load_tags
from vessel_model import ParameterError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def variables(regulator):
    return regulator.variables("DP_MAIN")


def test_every_tag_is_an_st_variable_of_the_same_type(variables):
    """tags.yaml checked against the compiled ST: no unknown name, no type mismatch."""
    check_against_program(load_tags(), variables)


def test_tag_check_names_a_wrong_type(variables):
    """A REAL declared as INT in the tag list is refused, naming the tag."""
    tags = load_tags()
    bad = [dataclasses.replace(t, iec_type="INT") if t.tag == "GVL_IO.rSpNorth" else t
           for t in tags]  # fmt: skip
    with pytest.raises(ParameterError, match="rSpNorth"):
        check_against_program(bad, variables)


def test_reference_and_tags_name_the_same_signals():
    """The reference's inputs and outputs are exactly the tag list, with matching directions."""
    ins, outs = Regulator.tags()
    tags = load_tags()
    program = [t for t in tags if not t.runtime]
    assert {t.tag for t in program if t.direction == "to_plc"} == set(ins)
    assert {t.tag for t in program if t.direction == "from_plc"} == set(outs)


def test_gvl_par_is_generated_from_params_yaml():
    """plc/st/GVL_PAR.st is what `python -m plc.gvl_par` writes from plc/params.yaml."""
    out = subprocess.run([sys.executable, "-m", "plc.gvl_par", "--check"], cwd=ROOT,
                         capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, out.stderr


def test_st_parameters_equal_the_yaml(regulator):
    """The compiled GVL_PAR holds the YAML's gains (as float32)."""
    prog = regulator.instance("DP_MAIN", cycle_ms=50)
    p = Regulator().p
    for k in range(3):
        assert prog[f"GVL_PAR.arKp[{k + 1}]"] == float(np.float32(p.kp[k]))
        assert prog[f"GVL_PAR.arKd[{k + 1}]"] == float(np.float32(p.kd[k]))
    assert prog["GVL_PAR.rCycleS"] == float(np.float32(p.cycle_s))


def test_softplc_link_refuses_a_tag_the_program_lacks():
    """Loading the soft-PLC link checks the tags against the ST, naming the bad tag."""
    tags = load_tags()
    tags[0] = dataclasses.replace(tags[0], tag="GVL_IO.rNoSuchInput")
    with pytest.raises(ParameterError, match="rNoSuchInput"):
        SoftPlcLink(tags)
