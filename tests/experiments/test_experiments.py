"""Each closed-loop experiment in a reduced size: its JSON keys, its figures, its own checks."""
import json
import math
import os

import pytest

from emobot_experiments.experiment import main as experiment_main


def _run(tmp_path, name, *args):
    out = tmp_path / name
    code = experiment_main([name, '--out', str(out), '--no-progress', *args])
    assert code == 0
    document = json.loads((out / f'{name}.json').read_text())
    assert document['figures']
    for figure in document['figures']:
        assert os.path.getsize(out / figure) > 1000
    return document


def test_hunger_learning_reduced(tmp_path):
    doc = _run(tmp_path, 'hunger_learning', '--seeds', '2', '--set', 'duration=65', '--jobs', '2')
    for key in ('runs', 'success_rate', 'mean_wall_seconds_per_run', 'per_seed',
                'foraging_by_box'):
        assert key in doc
    assert (doc['runs'] == 2 and 0.0 <= doc['success_rate'] <= 1.0
            and doc['mean_wall_seconds_per_run'] > 0)
    for seed in doc['per_seed']:
        assert seed['updates'] >= 2                      # punished at 30 s and 60 s at least
        assert set(seed['winners'].values()) <= {'braitenberg_3b', 'wall_follow_right'}
        assert seed['success'] == (list(seed['winners'].values())
                                   == list(doc['expected_winners'].values()))
    assert doc['per_seed'][0]['final_priorities'] != doc['per_seed'][1]['final_priorities']
    assert sum(doc['time_share_by_box'].values()) == pytest.approx(1.0, abs=1e-3)
    # the overall rate is the rate of all four boxes being right together, so it cannot exceed
    # any box's
    assert doc['success_rate'] <= min(doc['box_success_rate'].values())
    assert set(doc['winner_kept_from_initial_by_box']) == set(doc['expected_winners'])
    assert sorted(os.path.basename(f) for f in doc['figures']) == [
        'hunger_learning_paths.png', 'hunger_learning_priorities.png']
    # 65 s runs: only a box visited for 60 s of them is judged
    verdicts = doc['forager_verdicts_by_box']
    assert sum(sum(v.values()) for v in verdicts.values()) == 2 * 4
    judged = sum(v['match'] + v['mismatch'] for v in verdicts.values())
    assert doc['forager_judged_boxes'] == judged and judged <= doc['forager_compared_boxes'] <= 2
    assert (doc['winner_matches_forager_rate'] is None
            or 0.0 <= doc['winner_matches_forager_rate'] <= 1.0)


def test_forager_agreement_judges_the_winner_by_food_per_active_second():
    from emobot_experiments.hunger_learning import forager_agreement
    brb, wr = 'braitenberg_3b', 'wall_follow_right'
    active = [[600.0, 600.0], [50.0, 5.0], [0.0, 400.0], [100.0, 100.0], [600.0, 600.0]]
    found = [[40.0, 10.0], [1.0, 0.0], [0.0, 9.0], [0.0, 0.0], [22.0, 20.0]]
    # vL-like: Brb 4/min against 1/min, 4 standard errors apart; 55 s only; Brb never active;
    # no Food at all (neither earns more); 2.2 against 2.0/min, well within the noise of the counts
    assert forager_agreement(active, found, [brb, wr, wr, brb, wr], 60.0) == [
        'match', 'short', 'one-sided', 'tie-match', 'tie-mismatch']
    assert forager_agreement(active, found, [wr] * 5, 60.0)[0] == 'mismatch'
    # 1 meal is no measure
    assert forager_agreement(active, found, [wr] * 5, 50.0)[1] == 'tie-mismatch'
    # z 0: any difference
    assert forager_agreement(active, found, [wr] * 5, 60.0, z=0.0)[4] == 'mismatch'


def test_human_training_reduced(tmp_path):
    doc = _run(tmp_path, 'human_training', '--seeds', '1', '--set', 'duration=90', '--set',
               'hold=20')
    for key in ('minutes_to_avoid_median', 'avoided_runs', 'runs', 'presses'):
        assert key in doc
    # a behaviour the Fig. 10 matrix never selects needs no training at all
    never = _run(tmp_path / 'never', 'human_training', '--seeds', '1', '--set', 'target=orbit',
                 '--set', 'duration=30', '--set', 'hold=10')
    assert never['minutes_to_avoid_median'] == 0.0 and never['presses'] == [0]
    assert never['training_minutes_median'] == 0.0 and never['first_seen_minutes'] == [None]


def test_the_trainers_presses_land_on_the_behaviour_it_saw(tmp_path):
    """Fig. 10 chooses random_move from 7 s on (seed 1): a trainer that reacts after the selector's
    credit delay hits it with every press; one that presses at once hits what was there 1.5 s
    before."""
    base = ('human_training', '--seeds', '1', '--set', 'target=random_move', '--set',
            'duration=90', '--set', 'hold=20')
    reacting = _run(tmp_path / 'reacting', *base)
    assert reacting['presses'][0] >= 10 and reacting['presses_on_target'] == reacting['presses']
    assert reacting['first_seen_minutes'][0] > 0.0
    instant = _run(tmp_path / 'instant', *base, '--set', 'reaction=0')
    assert instant['presses_on_target'][0] < instant['presses'][0]


def test_human_training_rejects_an_unknown_target(tmp_path, capsys):
    assert experiment_main(['human_training', '--out', str(tmp_path),
                            '--set', 'target=dance']) == 1
    assert "target 'dance'" in capsys.readouterr().err


def test_human_training_refuses_a_matrix_where_fig10_does_not_win(tmp_path, capsys):
    assert experiment_main(['human_training', '--out', str(tmp_path),
                            '--set', 'unassigned_priority=100']) == 1
    assert 'assigned_priority must exceed unassigned_priority' in capsys.readouterr().err


def test_emotion_learning_reduced(tmp_path):
    doc = _run(tmp_path, 'emotion_learning', '--seeds', '2', '--set', 'duration=20', '--jobs', '2')
    assert set(doc['policies']) == {'emotion_learned', 'emotion_learned_som', 'emotion_valence',
                                    'emotion_state', 'fig10', 'random', 'q_learning'}
    for entry in doc['policies'].values():
        assert entry['seeds'] == 2
        for metric in ('mean_abs_drive', 'food_per_hour', 'contacts_per_hour',
                       'good_emotion_fraction'):
            spread = entry[metric]
            assert spread['min'] <= spread['mean'] <= spread['max'] and spread['std'] >= 0.0
        assert 0.0 <= entry['good_emotion_fraction']['mean'] <= 1.0
        assert sum(entry['behaviour_fraction'].values()) == pytest.approx(1.0, abs=1e-3)
    assert set(doc['policies']['fig10']['behaviour_fraction']) <= {
        'braitenberg_3b', 'wall_follow_left', 'wall_follow_right', 'position_at_object',
        'random_move', 'escape', 'sit_and_rest'}                # the 7 primitives Fig. 10 uses


def test_the_emotion_learner_and_q_learning_differ_only_in_the_reward():
    """One selector configuration but for the source: the emotions' relief or the drives'."""
    from dataclasses import asdict

    from emobot_experiments.emotion_learning import PARAMS, make_policy
    learned, q = make_policy('emotion_learned', 1, PARAMS), make_policy('q_learning', 1, PARAMS)
    a, b = asdict(learned.config), asdict(q.config)
    assert {key for key in a if a[key] != b[key]} == {'weights'}
    assert [name for name, weight in a['weights'].items() if weight] == ['relief']
    assert [name for name, weight in b['weights'].items() if weight] == ['drive_relief']
    c = learned.config
    assert c.rule == 'epsilon' and {'relief', 'drive_relief'} <= set(c.td_credit)
    assert c.epsilon == PARAMS['q_epsilon'] and c.td_rate == PARAMS['q_alpha']
    assert math.exp(-c.min_dwell / c.td_horizon) == pytest.approx(PARAMS['q_gamma'])


def test_emotion_learning_som_reduced(tmp_path):
    """The SOM row alone: a map of som_units units gives the boxes, adapted as the robot lives."""
    from emobot_experiments.closed_loop import ClosedLoop
    from emobot_experiments.emotion_learning import PARAMS, make_policy

    doc = _run(tmp_path, 'emotion_learning', '--seeds', '2', '--set', 'duration=20', '--set',
               'policies=emotion_learned_som', '--set', 'som_units=16', '--jobs', '1')
    assert (set(doc['policies']) == {'emotion_learned_som'}
            and doc['policies']['emotion_learned_som']['seeds'] == 2)
    assert 0.0 < doc['policies']['emotion_learned_som']['mean_abs_drive']['mean'] <= 1.0
    policy = make_policy('emotion_learned_som', 1, dict(PARAMS, som_units=16))
    start = policy.layout.prototypes.copy()
    assert policy.matrix().shape == (16, len(policy.layout.behaviours))
    loop = ClosedLoop(policy, world='default', seed=1)
    loop.run(5.0)
    assert policy.layout.updates == loop.ticks and policy.decision.box_label.startswith('unit ')
    assert not (policy.layout.prototypes == start).all()


def test_homeostasis_reduced(tmp_path):
    doc = _run(tmp_path, 'homeostasis', '--seeds', '2', '--set', 'duration=30', '--jobs', '2')
    keys = ('mean_abs_drive', 'balanced_fraction', 'saturated_fraction', 'good_emotion_fraction',
            'home_visits_per_hour', 'food_per_hour', 'rest_fraction', 'switches_per_minute',
            'contacts_per_hour')
    assert len(doc['per_seed']) == 2 and doc['per_seed'][0]['seed'] != doc['per_seed'][1]['seed']
    for key in keys:
        assert key in doc and all(key in seed for seed in doc['per_seed'])
    assert set(doc['balanced_fraction']) == {'fatigue', 'hunger', 'homesickness', 'curiosity'}
    assert set(doc['saturated_fraction']) == {'fear', 'anger', 'boredom', 'happiness'}
    for seeds_mean, values in ((doc['mean_abs_drive'],
                                [s['mean_abs_drive'] for s in doc['per_seed']]),
                               (doc['balanced_fraction']['hunger'],
                                [s['balanced_fraction']['hunger'] for s in doc['per_seed']])):
        # the top level is the mean over seeds
        assert seeds_mean == pytest.approx(sum(values) / 2, abs=1e-3)
    assert 0.0 <= doc['mean_abs_drive'] <= 1.0 and 0.0 <= doc['rest_fraction'] <= 1.0
    assert set(doc['goals']) >= {'mean_abs_drive', 'home_visits_per_hour', 'switches_per_minute'}
    assert all(isinstance(goal['met'], bool) for goal in doc['goals'].values())
    assert sorted(os.path.basename(f) for f in doc['figures']) == ['homeostasis_distributions.png',
                                                                    'homeostasis_trace.png']


def test_homeostasis_runs_in_a_world_given_by_path(tmp_path):
    import emobot_sim
    path = os.path.join(os.path.dirname(emobot_sim.__file__), 'worlds', 'open_room.yaml')
    doc = _run(tmp_path, 'homeostasis', '--seeds', '1', '--set', 'duration=10', '--set',
               f'world={path}')
    assert doc['world'] == 'open_room'
    assert experiment_main(['homeostasis', '--out', str(tmp_path / 'bad'),
                            '--set', 'world=nowhere']) == 1


def test_homeostasis_takes_readings_of_the_cores_and_refuses_unknown_ones(tmp_path, capsys):
    base = _run(tmp_path / 'base', 'homeostasis', '--seeds', '1', '--set', 'duration=20')
    flat = _run(tmp_path / 'flat', 'homeostasis', '--seeds', '1', '--set', 'duration=20',
                '--set', 'readings=ivs.fatigue_rise_time=1e6 ivs.fatigue_fall_time=1e6')
    assert (base['mean_abs_by_drive']['fatigue'] > 0.0
            and flat['mean_abs_by_drive']['fatigue'] == 0.0)
    for bad, message in (('ivs.nonsense=1', "ivs has no parameter 'nonsense'"),
                         ('brain.x=1', 'PART one of'),
                         ('sensors.home_on_lux=bright', 'is not a number')):
        assert experiment_main(['homeostasis', '--out', str(tmp_path / 'bad'),
                                '--set', f'readings={bad}']) == 1
        assert message in capsys.readouterr().err


def test_clearance_reduced_and_its_goal_can_fail(tmp_path, capsys):
    worlds = 'default,generated:7'
    doc = _run(tmp_path / 'ok', 'clearance', '--seeds', '1', '--set', 'duration=5', '--set',
               f'worlds={worlds}', '--set', 'primitives=forward,turn_left')
    assert set(doc['worst_by_primitive']) == {'forward', 'turn_left'}
    assert len(doc['runs']) == 4 and all(run['contacts'] == 0 for run in doc['runs'])
    for by_world in doc['worst_by_world'].values():
        assert set(by_world) == set(worlds.split(','))
    assert doc['worst_shipped']['forward'] == doc['worst_by_world']['forward']['default']
    assert doc['worst_generated']['forward'] == doc['worst_by_world']['forward']['generated:7']
    assert doc['goal_met'] is True
    # in a box 0.66 m x 0.56 m the body (0.45 m x 0.35 m) is nearer than 0.10 m to a wall
    # wherever it is
    box = tmp_path / 'box.yaml'
    box.write_text(
        'name: box\nsize: [0.66, 0.56]\nwalls:\n'
        '  - {id: outer, closed: true, points: [[0, 0], [0.66, 0], [0.66, 0.56], [0, 0.56]]}\n'
        'lights: []\nhome: {x: 0.33, y: 0.28, rx: 0.1, ry: 0.1, lux: 400.0}\n'
        'start: {x: 0.33, y: 0.28, yaw: 0}\n')
    near = _run(tmp_path / 'near', 'clearance', '--seeds', '1', '--set', 'duration=1',
                '--set', f'worlds={box}', '--set', 'primitives=sit_and_rest',
                '--set', 'start_clearance=0.03')
    assert near['worst_by_primitive']['sit_and_rest'] < 0.10 and near['goal_met'] is False
    for bad, message in (('primitives=dance', "unknown primitives ['dance']"),
                         ('worlds=nowhere', 'nowhere')):
        assert experiment_main(['clearance', '--out', str(tmp_path / 'bad'), '--set', bad]) == 1
        assert message in capsys.readouterr().err


def test_realvalued_reduced(tmp_path):
    doc = _run(tmp_path, 'realvalued', '--seeds', '2', '--set', 'duration=40', '--set', 'bins=2',
               '--jobs', '2')
    assert set(doc['policies']) == {'trained', 'untrained', 'random'}
    for name, entry in doc['policies'].items():
        assert entry['seeds'] == 2
        for metric in ('coverage', 'home_visits_per_hour', 'food_per_hour', 'mean_valence',
                       'effective_behaviours'):
            spread = entry[metric]
            assert spread['min'] <= spread['mean'] <= spread['max'] and spread['std'] >= 0.0
        assert 0.0 < entry['coverage']['mean'] < 1.0
        assert set(entry['mean_value']) == {'boredom', 'curiosity', 'home_sweet_home', 'joy',
                                            'tiredness'}
        assert len(entry['behaviour_fraction_by_bin']) == 2
        assert sum(entry['behaviour_fraction'].values()) == pytest.approx(1.0, abs=1e-3)
        # only the trained network learns
        assert (entry['updates']['min'] > 0) == (name == 'trained')
    # 13 decisions over 12 primitives
    assert doc['policies']['random']['effective_behaviours']['mean'] > 5
