"""The manual's Python example (docs/vessel-model.md, once the README's) runs as written,
and does what its comments say."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "docs" / "vessel-model.md"


def test_the_manuals_python_example_runs():
    """Executing the example leaves a vessel whose port azimuth pushes to starboard."""
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, f"{README.name} lost its Python example"
    namespace: dict = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(blocks[0], str(README), "exec"), namespace)
    vessel = namespace["vessel"]
    # 80 rpm at 90° (210 kN to starboard) outweighs bt1 at −50 % (138 kN to port)
    assert vessel.thrusters.force[1] > 0.0
    assert vessel.sensors.frame["az_ps_angle_deg"] > 45.0
