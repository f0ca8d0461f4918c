"""The benchmark: its in-process part, and the ping-pong floor through real rclpy processes."""
import json
import os
import subprocess

import pytest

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


def test_the_ticking_time_is_read_from_the_simulators_log(tmp_path):
    log = tmp_path / 'sim.log'
    log.write_text('[INFO] [100.250000000] [sim]: lockstep: waiting for the graph to settle\n'
                   '[INFO] [101.500000000] [sim]: lockstep: starting; subscribers of sensors/frame: 3\n'
                   '[INFO] [101.600000000] [ivs]: lockstep: starting\n'
                   '[INFO] [103.000000000] [sim]: end_time 30 s reached after 601 ticks: shutting down\n')
    assert bench.ticking_time(str(log)) == (1.5, 601)
    log.write_text('[INFO] [101.500000000] [sim]: lockstep: starting\n')
    with pytest.raises(bench.BenchError, match='no first tick and end_time'):
        bench.ticking_time(str(log))


def test_the_floor_ratios_put_each_graphs_tick_beside_the_pingpong_floor():
    ratios = bench.floor_ratios({'lockstep_rtf': 20.0, 'composed_lockstep_rtf': 40.0,
                                 'pingpong_rtt_ms': {'p50': 0.2, 'p99': 1.0}})
    assert ratios == {'pingpong_floor_tick_ms': 0.5, 'lockstep_tick_ms': 2.5, 'lockstep_tick_over_floor': 5.0,
                      'composed_lockstep_tick_ms': 1.25, 'composed_lockstep_tick_over_floor': 2.5}
    assert bench.floor_ratios({'lockstep_rtf': 20.0}) == {'lockstep_tick_ms': 2.5}


@pytest.mark.slow
def test_the_bench_reports_both_lockstep_graphs_against_the_floor_of_the_same_run(tmp_path, capsys):
    out = tmp_path / 'bench.json'
    assert bench.main(['--only', 'lockstep,pingpong,composed_lockstep', '--graph-duration', '4', '--pings', '50',
                       '--json', str(out)]) == 0
    document = json.loads(out.read_text())
    results, goals = document['results'], document['goals']
    assert document['errors'] == {}
    assert document['settings']['parts'] == ['lockstep', 'composed_lockstep', 'pingpong']
    assert 'headless_rtf' not in results and goals['headless_rtf']['met'] is None
    floor = results['pingpong_floor_tick_ms']
    assert floor == pytest.approx(2.5 * results['pingpong_rtt_ms']['p50'], abs=1e-3)
    for key in ('lockstep', 'composed_lockstep'):
        rtf = results[f'{key}_rtf']
        assert rtf > 0 and results[f'{key}_startup_s'] > 0
        assert results[f'{key}_tick_ms'] == pytest.approx(1000.0 / (20.0 * rtf), rel=0.01)
        assert results[f'{key}_tick_over_floor'] == pytest.approx(results[f'{key}_tick_ms'] / floor, abs=0.1)
    assert goals['composed_lockstep_rtf'] == {'goal': '>= 50', 'value': results['composed_lockstep_rtf'],
                                              'met': results['composed_lockstep_rtf'] >= 50}
    assert goals['lockstep_rtf']['met'] == (results['lockstep_rtf'] >= 25)
    err = capsys.readouterr().err
    assert 'bench: goal composed_lockstep_rtf >= 50: ' in err


def test_an_unknown_part_is_refused(capsys):
    assert bench.main(['--only', 'lockstep,warp']) == 2
    assert '--only' in capsys.readouterr().err
