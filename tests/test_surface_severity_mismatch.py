"""The surface-only stick-slip severity (indicators.bit_speed_from_surface) when the real string differs
from the twin's model of it: the 'real' string has 10 % softer drill pipe (shear modulus 71.4 GPa instead
of 79.3) and a different BHA (240 m of 6.75 in collars instead of 180 m of 6.5 in); the estimate inverts the
design string's transmission line from the real string's top-drive speed and surface torque. Measured
error of the severity against the real bit's: -4.4 % at 60 rpm, -8.2 % at 90 rpm (README); held within
10 %."""
import copy
from pathlib import Path

import pytest
import yaml

from drill_twin.models.axial_torsional import AxialTorsionalModel
from drill_twin.scene import scene_from_dict
from drill_twin.twin import Twin
from drill_twin.twin.indicators import StickSlipMonitor

SCENE = Path(__file__).resolve().parents[1] / "config" / "scenes" / "stick_slip_vertical_5000m.yaml"


def real_and_design(rpm):
    design = yaml.safe_load(SCENE.read_text())
    design["setpoints"]["rpm"] = rpm
    real = copy.deepcopy(design)
    for comp in real["string"]:
        if comp["type"] == "drill_pipe":
            comp["shear_modulus"] = "71.37e9 Pa"  # 10 % below the design's steel
    assert real["string"][1]["type"] == "collar"
    real["string"][1].update(length="240 m", od="6.75 in")
    return scene_from_dict(real), scene_from_dict(design)


@pytest.mark.slow
@pytest.mark.parametrize("rpm", [60, 90])
def test_surface_only_severity_on_a_string_that_differs_from_the_model(rpm):
    real, design = real_and_design(rpm)
    twin = Twin.from_scene(real)
    rec = twin.run(45.0)
    model = AxialTorsionalModel.from_scene(design)
    assert model.first_torsional_period_s() != pytest.approx(twin.period_estimate_s, rel=0.03)  # really differs
    mon = StickSlipMonitor(twin.monitor.window_s, model.torsional_stiffness_nm_rad(),
                           smoothing_s=model.torsional_wave_time_s(), line=model.torsional_stages())
    for i in range(rec["t_s"].size):
        mon.update(rec["t_s"][i], rec["bit_rpm"][i], rec["surface_torque_nm"][i], rec["top_drive_rpm"][i],
                   rec["wob_n"][i])
    ind = mon.indicators()
    t, lag = rec["t_s"], ind.torque_estimate_lag_s
    bit = rec["bit_rpm"][(t >= t[-1] - lag - ind.window_s - 1e-9) & (t <= t[-1] - lag + 1e-9)]
    true = (bit.max() - bit.min()) / (2 * bit.mean())
    assert true > 0.3  # stick-slip to estimate
    assert ind.severity_from_torque == pytest.approx(true, rel=0.10)
