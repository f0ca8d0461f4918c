"""Small faults (issue 16) in the shared pieces: YAML reading, temp files, log budgets, pipes."""
import os
import signal
import subprocess

import pytest

from emobot_common import files
from emobot_common.log_budget import LogBudget

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')


def test_yaml_numbers_are_read_as_yaml_1_2_reads_them(tmp_path):
    path = tmp_path / 'n.yaml'
    path.write_text('a: 2e1\nb: 1.5e3\nc: -1E-3\nd: 12\ne: 1.0\nf: .inf\ng: "2e1"\n')
    assert files.read_yaml(str(path)) == {'a': 20.0, 'b': 1500.0, 'c': -0.001, 'd': 12, 'e': 1.0,
                                          'f': float('inf'), 'g': '2e1'}


def test_a_key_given_twice_is_refused_naming_the_file_and_lines(tmp_path):
    path = tmp_path / 'twice.yaml'
    path.write_text('home:\n  x: 1.0\n  y: 2.0\n  x: 3.0\n')
    with pytest.raises(
            ValueError,
            match=rf"(?s){path}: .*key 'x' given twice \(first on line 2\).*{path}\", line 4"):
        files.read_yaml(str(path), 'world file')


@pytest.mark.parametrize('text', ['', '\n# only a comment\n'])
def test_an_empty_file_is_named_as_empty(tmp_path, text):
    path = tmp_path / 'empty.yaml'
    path.write_text(text)
    with pytest.raises(ValueError, match=rf'^{path}: the world file is empty$'):
        files.read_yaml(str(path), 'world file')


def test_an_empty_world_file_says_so():
    import tempfile

    from emobot_sim.world import load_world
    with tempfile.NamedTemporaryFile('w', suffix='.yaml') as handle:
        with pytest.raises(ValueError, match='the world file is empty'):
            load_world(handle.name)


def test_the_temporary_file_of_a_killed_writer_is_removed_by_the_next_write(tmp_path):
    target = tmp_path / 'checkpoint.json'
    # A writer killed between mkstemp and os.replace leaves its temporary file (here: a child
    # process).
    code = ('import os, sys; from emobot_common import files\n'
            'with files.replacing(sys.argv[1]) as tmp:\n'
            '    open(tmp, "w").write("half")\n'
            '    os.kill(os.getpid(), 9)\n')
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, 'src', 'emobot_common'))
    done = subprocess.run(['python3', '-c', code, str(target)], env=env)
    assert done.returncode == -signal.SIGKILL
    left = [n for n in os.listdir(tmp_path) if n != 'checkpoint.json']
    assert len(left) == 1 and left[0].startswith('.checkpoint.json.')
    files.write_json_atomic(str(target), {'ok': True})
    assert sorted(os.listdir(tmp_path)) == ['checkpoint.json']


def test_a_temporary_file_of_a_live_writer_is_left_alone(tmp_path):
    target = tmp_path / 'm.json'
    with files.replacing(str(target)) as tmp:
        open(tmp, 'w').write('{}')
        files.write_json_atomic(str(target), {'other': 1})     # a second write meanwhile
        assert os.path.exists(tmp)


def test_a_log_budget_shows_each_message_up_to_the_burst_and_counts_the_rest():
    budget = LogBudget(period=5.0, burst=2)
    assert [budget.take(t) for t in (0.0, 1.0, 2.0, 3.0)] == [0, 0, None, None]
    assert budget.take(5.0) == 2                         # the next window says what was held back
    assert budget.take(5.1) == 0


@pytest.mark.parametrize('command',
                         [['emobot_selector', 'matrix_dump'], ['emobot_ivs', 'ivs_replay']])
def test_a_tool_whose_reader_goes_away_stops_quietly(command):
    stdin = 't,active,food,home,distraction\n' + ''.join(f'{t},1,0,0,0\n' for t in range(20000))
    shell = f'{EMOBOT} exec {" ".join(command)} | head -n 2'
    done = subprocess.run(['bash', '-c', 'set -o pipefail; ' + shell], input=stdin,
                          capture_output=True, text=True, timeout=120)
    assert len(done.stdout.splitlines()) == 2
    assert 'Traceback' not in done.stderr and 'BrokenPipe' not in done.stderr, done.stderr


def test_exec_of_an_unknown_package_is_a_clear_error():
    done = subprocess.run([EMOBOT, 'exec', 'nosuchpkg', 'x'], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2
    assert "no executable 'x' in package 'nosuchpkg'" in done.stderr
    assert 'exec:' not in done.stderr and 'not found' not in done.stderr
