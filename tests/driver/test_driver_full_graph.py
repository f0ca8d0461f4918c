"""The whole EMOBOT graph on the emulated board: `run --driver hardware`, not the simulator, as
separate processes and composed in one (`--compose`)."""
import json
import os
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RUN_EXE = os.path.join(ROOT, 'install', 'emobot_bringup', 'lib', 'emobot_bringup', 'run')
DURATION = 12.0    # wall seconds


@pytest.mark.parametrize('compose', [False, True], ids=['processes', 'composed'])
def test_the_graph_drives_the_robot_through_the_driver(board, ros_env, tmp_path, compose):
    # The installed runner, as `scripts/emobot run` starts it (the test command has prepared
    # the workspace).
    args = [RUN_EXE, '--driver', 'hardware', '--port', board.path, '--duration', str(DURATION),
            '--no-record', '--run-dir', str(tmp_path / 'run'),
            '--domain-id', ros_env['ROS_DOMAIN_ID']] + (['--compose'] if compose else [])
    result = subprocess.run(args, env=ros_env, capture_output=True, text=True,
                            timeout=DURATION + 60)
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / 'run' / 'run.json').read_text())
    assert summary['ended_by'] == 'duration' and summary['failed'] == []
    # One process holds every node when composed; its log has the driver's lines.
    process = 'compose' if compose else 'driver'
    assert process in summary['nodes'] and 'sim' not in summary['nodes']
    # The robot moved on the graph's commands, and was left stopped.
    moving = [entry for entry in board.motor_log if entry[2:] != (0, 0)]
    assert len(moving) > 20
    assert board.travelled > 0.05 or board.turned > 0.3
    assert board.motor_log[-1][2:] == (0, 0)
    log = (tmp_path / 'run' / 'logs' / f'{process}.log').read_text()
    assert 'link up' in log
