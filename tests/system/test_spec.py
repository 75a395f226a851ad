from __future__ import annotations

import math

import pytest
from pydantic import ValidationError

from lfckit.system import Area, System, TieLine, paper_two_area


def test_aliases_two_H_and_classic_form():
    a = Area(D=0.015, two_H=0.1667, R=3.0, Tg=0.08, Tt=0.4)
    assert a.M == 0.1667 and a.B == pytest.approx(0.015 + 1 / 3)
    c = Area(Kps=120.0, Tps=20.0, R=2.4, Tg=0.08, Tt=0.3)
    assert c.D == pytest.approx(1 / 120) and c.M == pytest.approx(20 / 120)


def test_tie_line_ks():
    t = TieLine(between=(1, 2), Ks=0.545)
    assert t.T == pytest.approx(0.545 / (2 * math.pi))
    assert t.Ks == pytest.approx(0.545)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(D=0.015, M=0.1667, R=3.0, Tg=-0.08, Tt=0.4), "greater than 0"),
        (dict(D=0.015, M=0.1667, R=3.0, Tg=float("nan"), Tt=0.4), "finite"),
        (dict(D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4, Tx=1), "Extra inputs"),
        (dict(D=0.015, M=0.1667, two_H=0.2, R=3.0, Tg=0.08, Tt=0.4), "not both"),
    ],
)
def test_bad_area(kwargs, match):
    with pytest.raises(ValidationError, match=match):
        Area(**kwargs)


def test_system_checks_tie_lines():
    a = Area(D=0.015, M=0.1667, R=3.0, Tg=0.08, Tt=0.4)
    with pytest.raises(ValidationError, match="refers to area 3"):
        System(areas=[a, a], tie_lines=[TieLine(between=(1, 3), T=0.1)])
    with pytest.raises(ValidationError, match="duplicate"):
        System(
            areas=[a, a], tie_lines=[TieLine(between=(1, 2), T=0.1), TieLine(between=(2, 1), T=0.2)]
        )


def test_paper_preset_table1():
    s = paper_two_area()
    assert [a.M for a in s.areas] == [0.1667, 0.2017]
    assert s.tie_lines[0].T == 0.2
    assert s.areas[0].gdb.width == 0.001 and s.areas[0].grc.rate == 0.1
