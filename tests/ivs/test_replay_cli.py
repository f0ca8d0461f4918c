"""ivs_replay as a process: CSV in, CSV out, and every kind of malformed input refused whole."""
import csv
import io
import os
import subprocess

import pytest

from emobot_ivs.parameters import DEFAULTS

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXE = os.path.join(ROOT, 'install', 'emobot_ivs', 'lib', 'emobot_ivs')
OUT_HEADER = ['t', 'fatigue', 'hunger', 'homesickness', 'curiosity', 'fear', 'anger', 'boredom',
              'happiness']


def run(tool, stdin='', *args):
    path = os.path.join(EXE, tool)
    assert os.access(path, os.X_OK), (
        f'{path} not installed: run the tests through scripts/emobot test')
    return subprocess.run([path, *args], input=stdin, capture_output=True, text=True, timeout=60)


def test_replay_writes_one_row_per_input_with_the_documented_header():
    text = ('t,active,food,home,distraction\n'
            '0,1,0,0,0\n'
            '12,1,0,0,0\n'       # 12 s active: Fa +0.1, Hu +0.2, Ho +0.05, Cu +0.2
            '12,1,1,0,0\n'       # same instant, food appears: Hu −2/3
            '15,0,1,1,1\n')      # 3 s resting at home, distracted, food still seen
    result = run('ivs_replay', text, '--set', 'update_rate=5')
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == OUT_HEADER
    values = [[float(v) for v in row] for row in rows[1:]]
    assert [row[0] for row in values] == [0.0, 12.0, 12.0, 15.0]
    assert values[0][1:] == [0.0] * 8
    assert values[1][1:5] == pytest.approx([0.1, 0.2, 0.05, 0.2])
    assert values[2][1:5] == pytest.approx([0.1, 0.2 - 2 / 3, 0.05, 0.2])
    assert values[2][5:] == values[1][5:]                                  # Δt = 0: emotions hold
    # Curiosity 0.2 − 3 s·1/s would be −2.8: clamped at −1
    assert values[3][1:5] == pytest.approx([0.1 - 3 / 40, 0.2 - 2 / 3, 0.05 - 3 / 20, -1.0])


def test_set_overrides_a_parameter_by_its_node_name():
    text = 't,active,food,home,distraction\n0,0,0,0,0\n10,0,0,0,0\n'
    integrator = ('--set', 'fear_relaxation_time=1e9')  # no relaxation: a plain integrator
    default = run('ivs_replay', text, *integrator)
    result = run('ivs_replay', text, *integrator, '--set', 'fear_decay=0.05', '--set',
                 'fear_initial=0.9')
    assert result.returncode == 0 and default.returncode == 0, result.stderr
    fear = [float(out.stdout.splitlines()[-1].split(',')[5]) for out in (result, default)]
    # the drives do not depend on Fear, so only the start and the constant decay differ
    assert fear[0] - fear[1] == pytest.approx(0.9 - 10 * (0.05 - DEFAULTS['fear_decay']), abs=1e-6)


def test_an_input_with_a_header_only_gives_a_header_only():
    result = run('ivs_replay', 't,active,food,home,distraction\r\n')
    assert result.returncode == 0 and result.stdout == ','.join(OUT_HEADER) + '\n'


def test_the_sim62_set_writes_its_own_header():
    result = run('ivs_replay', 't,active,food,home,distraction\n0,1,0,0,0\n', '--set',
                 'value_set=sim62')
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[0] == 't,boredom,curiosity,home_sweet_home,joy,tiredness'


@pytest.mark.parametrize('body, message', [
    ('0,1,0,0,0\n1,1,0,0\n', 'row 1 (line 3): 4 fields'),
    ('0,1,0,0,0\n1,1,0,x,0\n', 'row 1 (line 3): non-numeric'),
    ('0,1,0,0,0\n1,1,0,0,0\n0.5,1,0,0,0\n', 'row 2 (line 4): t = 0.5 goes backwards'),
    ('0,1,0,0,0\n1,2,0,0,0\n', 'row 1 (line 3): active = 2.0, must be 0 or 1'),
    ('0,1,0,0,0\n1,1,0,0,0.5\n', 'row 1 (line 3): distraction = 0.5'),
    ('0,1,0,nan,0\n', 'row 0 (line 2): home = nan'),
    ('inf,1,0,0,0\n', 'row 0 (line 2): t = '),
    ('0,1,0,0,0\n\n', 'row 1 (line 3): empty row'),
])
def test_a_malformed_row_exits_non_zero_naming_the_row_and_writes_nothing(body, message):
    result = run('ivs_replay', 't,active,food,home,distraction\n' + body)
    assert result.returncode != 0
    assert message in result.stderr
    assert result.stdout == ''


@pytest.mark.parametrize('text, args, message', [
    ('t,active,food,home\n0,1,0,0\n', (), 'header must be'),
    ('', (), 'header must be'),
    ('t,active,food,home,distraction\n0,1,0,0,0\n',
     ('--set', 'fear_decay=-3'), "'fear_decay' = -3.0"),
    ('t,active,food,home,distraction\n0,1,0,0,0\n',
     ('--set', 'bogus=1'), "unknown parameter 'bogus'"),
    ('t,active,food,home,distraction\n0,1,0,0,0\n',
     ('--set', 'fear_decay'), 'expected NAME=VALUE'),
])
def test_a_bad_header_or_override_is_refused(text, args, message):
    result = run('ivs_replay', text, *args)
    assert result.returncode != 0 and message in result.stderr and result.stdout == ''


def test_scenario_replay_and_plot_compose(tmp_path):
    scenario = run('ivs_scenario', '', '--duration', '60', '--rate', '10')
    assert scenario.returncode == 0, scenario.stderr
    assert len(scenario.stdout.splitlines()) == 602
    values = run('ivs_replay', scenario.stdout)
    assert values.returncode == 0, values.stderr
    (tmp_path / 'in.csv').write_text(scenario.stdout)
    (tmp_path / 'out.csv').write_text(values.stdout)
    png = tmp_path / 'ivs.png'
    plot = run('ivs_plot', '', str(tmp_path / 'out.csv'), str(png), '--inputs',
               str(tmp_path / 'in.csv'))
    assert plot.returncode == 0, plot.stderr
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    # no temp file left
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith('.')] == []


def test_plot_refuses_a_malformed_values_file_naming_it(tmp_path):
    bad = tmp_path / 'bad.csv'
    bad.write_text('t,fear\n0,0.1\n1,oops\n')
    result = run('ivs_plot', '', str(bad), str(tmp_path / 'x.png'))
    assert result.returncode != 0 and 'bad.csv: row 1' in result.stderr
    assert not (tmp_path / 'x.png').exists()
