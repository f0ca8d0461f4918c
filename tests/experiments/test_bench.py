"""The benchmark: its in-process part, and the ping-pong floor through real rclpy processes."""
import json
import os
import subprocess

import pytest

from emobot_experiments import bench, stalls

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PINGPONG = os.path.join(ROOT, 'install', 'emobot_experiments', 'lib', 'emobot_experiments',
                        'bench_pingpong')


def test_in_process_part_reports_every_rate_and_the_goals(tmp_path, capsys):
    out = tmp_path / 'bench.json'
    assert bench.main(['--skip-graph', '--headless-duration', '2', '--json', str(out)]) == 0
    document = json.loads(out.read_text())
    results = document['results']
    for key in ('headless_rtf', 'physics_only_rtf', 'simulator_rtf'):
        assert results[key] > 0
    assert abs(sum(results['headless_profile'].values()) - 1.0) < 0.01
    stages = results['headless_stage_us']
    assert list(stages) == ['sim_physics', 'sim_sensing', 'virtual_sensors', 'ivs', 'selector',
                            'bank_primitives', 'safety_memory', 'safety_apply', 'loop', 'tick']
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
        ping = subprocess.run([PINGPONG, '--ros-args', '-p', 'role:=ping', '-p', 'count:=20',
                               '-p', 'warmup:=5', '-p', 'timeout:=60.0'],
                              env=ros_env, capture_output=True, text=True, timeout=90)
    finally:
        pong.terminate()
        pong.wait(timeout=20)
    assert ping.returncode == 0, ping.stderr
    result = json.loads(ping.stdout.strip().splitlines()[-1])
    assert result['error'] is None
    assert len(result['rtt_ms']) == 20 and all(r > 0 for r in result['rtt_ms'])


def test_pingpong_refuses_an_unknown_role(ros_env):
    done = subprocess.run([PINGPONG, '--ros-args', '-p', 'role:=pang'], env=ros_env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and 'role' in done.stderr


def test_the_ticking_time_is_read_from_the_simulators_log(tmp_path):
    log = tmp_path / 'sim.log'
    log.write_text(
        '[INFO] [100.250000000] [sim]: lockstep: waiting for the graph to settle\n'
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
    assert ratios == {'pingpong_floor_tick_ms': 0.5, 'lockstep_tick_ms': 2.5,
                      'lockstep_tick_over_floor': 5.0, 'composed_lockstep_tick_ms': 1.25,
                      'composed_lockstep_tick_over_floor': 2.5}
    assert bench.floor_ratios({'lockstep_rtf': 20.0}) == {'lockstep_tick_ms': 2.5}


@pytest.mark.slow
def test_the_bench_reports_both_lockstep_graphs_against_the_floor_of_the_same_run(
        tmp_path, capsys):
    out = tmp_path / 'bench.json'
    assert bench.main(['--only', 'lockstep,pingpong,composed_lockstep', '--graph-duration', '4',
                       '--pings', '50', '--json', str(out)]) == 0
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
        assert (results[f'{key}_tick_over_floor']
                == pytest.approx(results[f'{key}_tick_ms'] / floor, abs=0.1))
    assert goals['composed_lockstep_rtf'] == {'goal': '>= 50',
                                              'value': results['composed_lockstep_rtf'],
                                              'met': results['composed_lockstep_rtf'] >= 50}
    assert goals['lockstep_rtf']['met'] == (results['lockstep_rtf'] >= 25)
    err = capsys.readouterr().err
    assert 'bench: goal composed_lockstep_rtf >= 50: ' in err


def test_an_unknown_part_is_refused(capsys):
    assert bench.main(['--only', 'lockstep,warp']) == 2
    assert '--only' in capsys.readouterr().err


def test_the_stall_rule_puts_each_tick_above_the_threshold_down_to_what_the_evidence_shows():
    # Ticks 50 ms apart; median latency 2 ms. Run-queue wait of the tick's path: 1 ms per 20 ms
    # interval (the median rate, 50 ms/s), except 30 ms in the interval of the tick at 1.0 s.
    sensed = [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.5, 1.0, 1.5, 2.0, 9.0]
    latency = [2.0] * 7 + [20.0, 30.0, 12.0, 4.9, 15.0]
    gc_spans = [(0.505, 0.520), (1.5001, 1.5002)]  # 15 ms inside the tick at 0.5; 0.1 ms at 1.5
    waits = [(t / 50.0, (t + 1) / 50.0, 30.0 if t == 50 else 1.0) for t in range(200)]  # up to 4 s
    found = stalls.attribute_stalls(sensed, latency, gc_spans, waits, threshold_ms=5.0)
    assert found['count'] == 4 and found['baseline_ms'] == 2.0 and found['threshold_ms'] == 5.0
    assert found['by_cause'] == {'gc': 1, 'scheduling': 1, 'unknown': 2}
    by_time = {s['at_s']: s for s in found['worst']}
    assert by_time[0.5]['cause'] == 'gc' and by_time[0.5]['gc_ms'] == pytest.approx(15.0)
    # the median wait is taken off
    assert by_time[0.5]['sched_wait_ms'] == pytest.approx(0.0, abs=1e-9)
    assert (by_time[1.0]['cause'] == 'scheduling'
            and by_time[1.0]['sched_wait_ms'] == pytest.approx(29.0))
    assert by_time[1.5]['cause'] == 'unknown'  # neither explains half of the 10 ms excess
    # no sample covers it
    assert by_time[9.0]['cause'] == 'unknown' and not by_time[9.0]['sampled']
    assert [s['latency_ms'] for s in found['worst']] == [30.0, 20.0, 15.0, 12.0]
    assert stalls.attribute_stalls([], [], [], [])['count'] == 0


def test_the_samples_become_the_wait_of_the_tick_path_per_interval():
    # (monotonic s, {pid: (cpu ns, wait ns)}, (busy, total) jiffies); pid 3 comes late, pid 2 is
    # off the path.
    samples = [(0.0, {1: (0, 0), 2: (0, 0)}, (0, 100)),
               (0.02, {1: (5_000_000, 2_000_000), 2: (1_000_000, 7_000_000), 3: (0, 0)},
                (50, 200)),
               (0.04, {1: (6_000_000, 2_500_000), 3: (2_000_000, 1_000_000)}, (150, 300))]
    spans = stalls.intervals(samples, path={1, 3})
    assert [s[:5] for s in spans] == [(0.0, 0.02, 2.0, 5.0, 0.5), (0.02, 0.04, 1.5, 3.0, 1.0)]
    assert spans[0][5] == {1: 2.0, 2: 7.0} and spans[1][5] == {1: 0.5, 3: 1.0}
    described = stalls.describe({'at_s': 0.025, 'latency_ms': 10.0, 'cause': 'scheduling'}, spans,
                                {1: 'sim_node', 3: 'ivs_node'}, origin=0.005)
    assert described['at_s'] == 0.02 and described['machine_busy'] == 1.0
    assert described['wait_ms_by_process'] == {'ivs_node[3]': 1.0, 'sim_node[1]': 0.5}


def test_the_real_time_part_reports_the_latency_its_worst_case_and_the_stalls(tmp_path):
    out = tmp_path / 'bench.json'
    assert bench.main(['--only', 'realtime', '--realtime-duration', '5', '--json', str(out)]) == 0
    document = json.loads(out.read_text())
    results = document['results']
    assert document['errors'] == {} and document['settings']['realtime_duration_s'] == 5.0
    p50, p99, worst = (results[f'realtime_latency_{k}_ms'] for k in ('p50', 'p99', 'max'))
    assert all(isinstance(v, float) for v in (p50, p99, worst)) and 0 < p50 <= p99 <= worst
    assert isinstance(results['realtime_ticks'], int)
    assert results['realtime_ticks'] >= results['realtime_latency_samples'] > 0
    found = results['realtime_stalls']
    assert set(found['by_cause']) == {'gc', 'scheduling', 'unknown'}
    assert sum(found['by_cause'].values()) == found['count'] >= len(found['worst'])
    if found['count']:
        assert found['worst'][0]['latency_ms'] == worst
    for stall in found['worst']:
        assert stall['latency_ms'] > found['threshold_ms'] and stall['cause'] in found['by_cause']
    machine = results['realtime_machine']
    assert (machine['samples'] > 0 and 0.0 <= machine['busy_share'] <= 1.0
            and machine['sampler_cpu_s'] > 0)
    assert {'sim_node', 'behaviour_node', 'bench_latency_p'} <= set(machine['sampled_processes'])
    assert len(results['realtime_probe_gc']['collections']) == 3
    assert document['goals']['realtime_latency_p99_ms']['met'] == (p99 <= 5.0)
