"""Both nodes refuse bad parameters at start-up: one line naming the parameter, and exit code 1."""
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IVS = os.path.join(ROOT, 'install', 'emobot_ivs', 'lib', 'emobot_ivs', 'ivs_node')
SENSORS = os.path.join(ROOT, 'install', 'emobot_sensors', 'lib', 'emobot_sensors',
                       'virtual_sensors_node')


@pytest.mark.parametrize('exe, param, named', [
    (IVS, 'fear_decay:=-1.0', 'fear_decay'),
    (IVS, 'value_set:=happy', 'value_set'),
    (IVS, 'hunger_initial:=2.0', 'hunger_initial'),
    (SENSORS, 'food_off_lux:=90.0', 'food_off_lux'),
    (SENSORS, 'distraction_window:=0.0', 'distraction_window'),
])
def test_a_bad_parameter_stops_the_node(ros_env, exe, param, named):
    assert os.access(exe, os.X_OK), (
        f'{exe} not installed: run the tests through scripts/emobot test')
    result = subprocess.run([exe, '--ros-args', '-p', param], env=ros_env, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 1, result.stderr
    errors = [line for line in result.stderr.splitlines() if 'error:' in line]
    assert len(errors) == 1 and named in errors[0], result.stderr
