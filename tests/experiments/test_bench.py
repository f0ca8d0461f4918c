"""The benchmark: its in-process part, and the ping-pong floor through real rclpy processes."""
import json
import os
import subprocess

from emobot_experiments import bench

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PINGPONG = os.path.join(ROOT, 'install', 'emobot_experiments', 'lib', 'emobot_experiments', 'bench_pingpong')


def test_in_process_part_reports_every_rate_and_the_goals(tmp_path, capsys):
    out = tmp_path / 'bench.json'
    assert bench.main(['--skip-graph', '--headless-duration', '2', '--json', str(out)]) == 0
    document = json.loads(out.read_text())
    results = document['results']
    for key in ('headless_rtf', 'physics_only_rtf', 'simulator_rtf'):
        assert results[key] > 0
    assert abs(sum(results['headless_profile'].values()) - 1.0) < 0.01
    stages = results['headless_stage_us']
    assert list(stages) == ['sim_physics', 'sim_sensing', 'virtual_sensors', 'ivs', 'selector', 'bank_primitives',
                            'safety_memory', 'safety_apply', 'loop', 'tick']
    assert all(stages[key] > 0 for key in stages if key != 'loop')     # every stage's clock ran
    assert document['goals']['headless_rtf']['met'] == (results['headless_rtf'] >= 500)
    assert document['goals']['lockstep_rtf']['met'] is None and document['errors'] == {}
    assert json.loads(capsys.readouterr().out) == document


def test_bad_durations_are_refused(capsys):
    assert bench.main(['--skip-graph', '--headless-duration', '0']) == 2
    assert '--headless-duration' in capsys.readouterr().err


def test_pingpong_processes_measure_round_trips(ros_env):
    pong = subprocess.Popen([PINGPONG, '--ros-args', '-p', 'role:=pong'], env=ros_env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        ping = subprocess.run([PINGPONG, '--ros-args', '-p', 'role:=ping', '-p', 'count:=20', '-p', 'warmup:=5',
                               '-p', 'timeout:=60.0'], env=ros_env, capture_output=True, text=True, timeout=90)
    finally:
        pong.terminate()
        pong.wait(timeout=20)
    assert ping.returncode == 0, ping.stderr
    result = json.loads(ping.stdout.strip().splitlines()[-1])
    assert result['error'] is None
    assert len(result['rtt_ms']) == 20 and all(r > 0 for r in result['rtt_ms'])


def test_pingpong_refuses_an_unknown_role(ros_env):
    done = subprocess.run([PINGPONG, '--ros-args', '-p', 'role:=pang'], env=ros_env, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 1 and 'role' in done.stderr
