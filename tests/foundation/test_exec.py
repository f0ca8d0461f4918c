"""`scripts/emobot exec` runs installed executables as `ros2 run` does: args, stdin, exit code."""
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')


def emobot_exec(*args, stdin=''):
    return subprocess.run([EMOBOT, 'exec', *args], input=stdin, capture_output=True, text=True,
                          timeout=120)


def test_arguments_stdin_and_stdout_pass_through():
    rows = 't,active,food,home,distraction\n0,1,0,0,0\n60,1,0,0,0\n'
    result = emobot_exec('emobot_ivs', 'ivs_replay', '--set', 'fatigue_initial=0.25', stdin=rows)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert lines[0].startswith('t,fatigue,hunger')
    fatigue = [float(line.split(',')[1]) for line in lines[1:]]
    assert fatigue[0] == 0.25                       # the --set argument arrived
    assert abs(fatigue[1] - (0.25 + 60 / 120)) < 1e-9  # the stdin rows arrived (eq. 1, Active)


def test_the_exit_code_passes_through():
    result = emobot_exec('emobot_ivs', 'ivs_replay',
                         stdin='t,active,food,home,distraction\n0,1,0,0,7\n')
    assert result.returncode not in (0, None)
    assert 'row' in result.stderr


def test_an_unknown_executable_is_named():
    result = emobot_exec('emobot_ivs', 'no_such_tool')
    assert result.returncode != 0
    assert 'no_such_tool' in result.stderr
