"""bench twin's friction-law case: each law runs with the physics it adds (LAW_SETTINGS), and the report lists it."""
import pytest

from drill_twin.bench import twin as bench_twin
from drill_twin.physics.friction_laws import BIT_FRICTION_LAWS


def test_every_law_setting_names_a_law_and_reaches_its_scene():
    assert set(bench_twin.LAW_SETTINGS) <= set(BIT_FRICTION_LAWS)
    br = bench_twin.goal_scene(5000.0, law="lugre_dwell").section("bit_rock")
    assert br.friction_law == "lugre_dwell"
    assert br.dwell_gain == pytest.approx(0.03)
    assert br.dwell_time_s == pytest.approx(0.05)
    assert br.bristle_damping_s_rad == pytest.approx(0.073)
    assert bench_twin.goal_scene(5000.0, law="karnopp").section("bit_rock").dwell_gain == 0.0


def test_the_law_case_runs_the_stiction_laws_against_their_own_reference():
    r = bench_twin.measure([], [10.0], [1e-3], 1.0, laws=["lugre_dwell"])
    rows = [x for x in r["laws"] if x["law"] == "lugre_dwell"]
    assert [x.get("reference", False) for x in rows] == [False, True]
    assert rows[1]["bit_rpm_err_pct"] == 0.0 and rows[0]["steps"] > 0
    assert "| lugre_dwell | 10 | 1e-03 |" in bench_twin.markdown(r)
