"""A tool started beside a run joins it: the live-run records and `scripts/emobot exec`."""
import json
import os
import pty
import select
import signal
import subprocess
import time

import pytest

from emobot_bringup import live_runs

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')


@pytest.fixture
def live_dir(tmp_path, monkeypatch):
    directory = tmp_path / 'live'
    monkeypatch.setenv(live_runs.LIVE_DIR_ENV, str(directory))
    return directory


def test_the_newest_live_run_is_joined_and_gone_or_broken_records_are_skipped(live_dir):
    assert live_runs.join(environ={}) == (
        {}, 'no live run found on this machine: ROS_DOMAIN_ID is the default, 0')
    older = live_runs.record(17, 'localhost', '/runs/a')
    newer = live_runs.record(42, 'subnet', '/runs/b')
    entry = json.loads(open(older).read())
    entry['started'] -= 60.0
    open(older, 'w').write(json.dumps(entry))
    gone = subprocess.Popen(['true'])
    gone.wait()
    (live_dir / '7.json').write_text(json.dumps({'domain_id': 7, 'pid': gone.pid,
                                                 'started': time.time() + 9,
                                                 'run_dir': '/runs/gone'}))
    (live_dir / '8.json').write_text('{"domain_id": 8, "pid": ')         # a half-written record
    assert [r['domain_id'] for r in live_runs.live_runs()] == [42, 17]
    assignments, message = live_runs.join(environ={})
    assert assignments == {'ROS_DOMAIN_ID': '42', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}
    assert '/runs/b' in message and '1 older live run' in message
    # a domain the user chose is kept, with a hint when no live run is on it
    assert live_runs.join(5, environ={})[0] == {'ROS_DOMAIN_ID': '5'}
    assignments, message = live_runs.join(environ={'ROS_DOMAIN_ID': '3'})
    assert assignments == {} and 'give --domain-id 42' in message
    assert 'give --domain-id' not in live_runs.join(environ={'ROS_DOMAIN_ID': '17'})[1]
    live_runs.forget(newer)
    assert [r['domain_id'] for r in live_runs.live_runs()] == [17]


def test_latest_points_at_the_newest_run_directory(tmp_path):
    for name in ('20261216-120000', '20261216-120500'):
        (tmp_path / name).mkdir()
        live_runs.link_latest(str(tmp_path / name))
    assert os.readlink(tmp_path / 'latest') == '20261216-120500'
    assert sorted(os.listdir(tmp_path)) == ['20261216-120000', '20261216-120500', 'latest']


def _read_until(master, wanted, process, timeout):
    text, deadline = '', time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        if select.select([master], [], [], 0.5)[0]:
            try:
                text += os.read(master, 4096).decode(errors='replace')
            except OSError:
                break
        if all(w in text for w in wanted):
            return text
    raise AssertionError(f'never saw {wanted} (exit {process.poll()}):\n{text}')


def test_teleop_from_another_terminal_joins_the_live_run(ros_env, tmp_path, live_dir):
    """The README's teleop command, as written, in a second terminal: no domain given anywhere."""
    env = {k: v for k, v in ros_env.items()
           if k not in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    env[live_runs.LIVE_DIR_ENV] = str(live_dir)
    run_dir = tmp_path / 'run'
    run = subprocess.Popen([EMOBOT, 'run', '--run-dir', str(run_dir), '--no-record',
                            '--speed', '1'],
                           env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    master, slave = pty.openpty()
    teleop = None
    try:
        deadline = time.monotonic() + 120
        while not live_runs.live_runs() and time.monotonic() < deadline and run.poll() is None:
            time.sleep(0.2)
        domain = live_runs.live_runs()[0]['domain_id']
        teleop = subprocess.Popen([EMOBOT, 'exec', 'emobot_selector', 'teleop_reward'], env=env,
                                  stdin=slave, stdout=slave, stderr=slave, start_new_session=True)
        os.close(slave)
        text = _read_until(master,
                           [f'joined the run {run_dir} (ROS_DOMAIN_ID={domain})', 'judging: '],
                           teleop, timeout=180)
        assert 'no live run' not in text
        os.write(master, b'\x03')
        assert teleop.wait(timeout=60) == 0
    finally:
        if teleop is not None and teleop.poll() is None:
            os.killpg(teleop.pid, signal.SIGKILL)
        os.close(master)
        run.send_signal(signal.SIGINT)
        _, err = run.communicate(timeout=120)
    assert run.returncode == 0, err
    assert live_runs.live_runs() == []                     # the run took its record with it
