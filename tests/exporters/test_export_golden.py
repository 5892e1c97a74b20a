"""Golden files: the paper's F[c1,c2] green TBA (c1=2, c2=5 and c1=3/2, c2=7/3) and the paper's Fig. 1
WTS (examples/wts_example.json) in every format. Regenerate after an intended change with
`MITLKIT_REGEN_GOLDEN=1 python3 -m pytest tests/exporters/test_export_golden.py` and review the diff.
"""
from __future__ import annotations

import os
from fractions import Fraction

import pytest

from mitlkit.exporters import EXTENSIONS, FORMATS, export_text
from mitlkit.systems.wts import WTS

from tests.support.paths import GOLDEN, WTS_EXAMPLE as EXAMPLE


def golden_objects(paper):
    return {
        "paper_F_2_5_green": paper(2, 5, name="F[2,5] green"),
        "paper_F_3_2_7_3_green": paper(Fraction(3, 2), Fraction(7, 3), name="F[3/2,7/3] green"),
        "wts_example": WTS.load(EXAMPLE),
    }


@pytest.mark.parametrize("stem", ["paper_F_2_5_green", "paper_F_3_2_7_3_green", "wts_example"])
@pytest.mark.parametrize("fmt", FORMATS)
def test_golden(stem, fmt, paper, checks):
    text = export_text(golden_objects(paper)[stem], fmt)
    path = GOLDEN / f"{stem}{EXTENSIONS[fmt]}"
    if os.environ.get("MITLKIT_REGEN_GOLDEN"):
        GOLDEN.mkdir(exist_ok=True)
        path.write_text(text, encoding="utf-8")
    assert path.exists(), f"missing golden file {path.name}; regenerate with MITLKIT_REGEN_GOLDEN=1"
    assert text == path.read_text(encoding="utf-8"), f"{path.name} changed; review and regenerate"
    {"uppaal": checks.check_uppaal, "tchecker": checks.parse_tchecker, "dot": checks.check_dot}.get(fmt, lambda t: None)(text)


def test_rational_golden_is_scaled(paper):
    xml = (GOLDEN / "paper_F_3_2_7_3_green.xml").read_text(encoding="utf-8")
    assert "const int SCALE = 6;" in xml and "time scale 6" in xml
    assert "F_3_2_7_3_green_c &gt;= 9" in xml and "F_3_2_7_3_green_c &lt;= 14" in xml
    tck = (GOLDEN / "paper_F_3_2_7_3_green.tck").read_text(encoding="utf-8")
    code = [line.split("#", 1)[0] for line in tck.splitlines()]
    assert "F_3_2_7_3_green_c>=9" in tck and not any("/" in line for line in code)
