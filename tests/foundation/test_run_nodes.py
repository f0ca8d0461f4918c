"""`scripts/emobot run --nodes LIST`: the names it takes and refuses, before any node starts."""
import os
import re

import pytest

from emobot_bringup import live_runs
from emobot_bringup.run import graph_names, parse_args, recording_here, started_here

WHOLE = ['recorder', 'behaviours', 'selector', 'ivs', 'virtual_sensors', 'sim', 'foxglove_bridge']


def test_the_named_nodes_are_the_part_started(tmp_path):
    args = parse_args(['--nodes', 'sim, virtual_sensors,ivs', '--domain-id', '7',
                       '--run-dir', str(tmp_path / 'r')])
    assert args.nodes == ['sim', 'virtual_sensors', 'ivs']
    assert graph_names(args) == WHOLE
    assert ([name for name in WHOLE if started_here(args, name)]
            == ['ivs', 'virtual_sensors', 'sim'])
    assert not recording_here(args)
    whole = parse_args(['--run-dir', str(tmp_path / 'r')])
    assert all(started_here(whole, name) for name in WHOLE) and recording_here(whole)


@pytest.mark.parametrize('extra, message', [
    (['--nodes', 'sim,sensors'],
     'unknown node.*sensors; the nodes of this graph are '
     'recorder,behaviours,selector,ivs,virtual_sensors,sim,foxglove_bridge'),
    (['--nodes', 'sim', '--driver', 'hardware'],
     r'unknown node\(s\) sim;.*,driver,.*\(with --driver sim\)'),
    (['--nodes', 'recorder', '--no-record'], r'the recorder is off'),
    (['--nodes', 'foxglove_bridge', '--no-foxglove'], r'the view is off'),
    (['--nodes', ','], 'no node named'),
])
def test_unknown_names_are_refused_listing_the_valid_ones(extra, message, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        parse_args(['--domain-id', '7', '--run-dir', str(tmp_path / 'r'), *extra])
    assert exit_.value.code == 2
    assert re.search(message, capsys.readouterr().err)


def test_a_part_needs_an_explicit_domain(tmp_path, capsys):
    with pytest.raises(SystemExit):
        parse_args(['--nodes', 'sim', '--run-dir', str(tmp_path / 'r')])
    assert '--nodes needs an explicit --domain-id' in capsys.readouterr().err


def test_each_part_has_a_live_record_of_its_own(tmp_path, monkeypatch):
    monkeypatch.setenv(live_runs.LIVE_DIR_ENV, str(tmp_path))
    whole = live_runs.record(5, 'localhost', '/runs/a')
    part = live_runs.record(6, 'subnet', '/runs/b', nodes=['sim'])
    assert whole.endswith('/5.json') and part.endswith(f'/6.{os.getpid()}.json')
    assert ({entry['domain_id']: entry.get('nodes') for entry in live_runs.live_runs()}
            == {5: None, 6: ['sim']})
