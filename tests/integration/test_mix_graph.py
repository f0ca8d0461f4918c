"""The mixing controller in the running graph (paper §5.2 μ): graded selections, blended commands.

`scripts/emobot run --controller mix --speed max` starts the real node
processes over DDS and records a bag. The selector's `selection` must carry
graded weights (the priorities' shares, not one-hot), and every `cmd_vel` must be
the blend the bank computes from the recorded sensor frame and selection of its
tick — replayed here on the same core — and differ from what the heaviest
behaviour alone would command, so the mix is not a switch in disguise.
"""
import os
import subprocess

import numpy as np

from emobot_common.contract import TOPIC_CMD_VEL, TOPIC_SELECTION, TOPIC_SENSOR_FRAME
from emobot_common.ros.convert import selection_weights, sensor_frame_from_msg

from emobot_bag.reading import read_messages
from emobot_behaviours.bank import BehaviourBank

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMOBOT = os.path.join(ROOT, 'scripts', 'emobot')
SEED, DURATION = 3, 20.0


def test_the_mix_controller_gets_graded_weights_and_blends_them(ros_env, tmp_path):
    bag = tmp_path / 'bag'
    done = subprocess.run([EMOBOT, 'run', '--duration', str(DURATION), '--speed', 'max',
                           '--seed', str(SEED), '--controller', 'mix', '--bag', str(bag),
                           '--run-dir', str(tmp_path / 'run'),
                           '--domain-id', ros_env['ROS_DOMAIN_ID']],
                          env=ros_env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    frame_topic, selection_topic, cmd_topic = ('/' + t for t in (TOPIC_SENSOR_FRAME,
                                                                 TOPIC_SELECTION, TOPIC_CMD_VEL))
    messages = read_messages(str(bag), [frame_topic, selection_topic, cmd_topic])
    frames = {t: sensor_frame_from_msg(m) for t, _, m in messages[frame_topic]}
    selections = {t: selection_weights(m) for t, _, m in messages[selection_topic]}
    commands = {t: (m.twist.linear.x, m.twist.angular.z) for t, _, m in messages[cmd_topic]}
    ticks = sorted(set(frames) & set(selections) & set(commands))
    assert len(ticks) >= 0.9 * DURATION * 20

    graded = [w for w in (selections[t] for t in ticks) if sum(v > 0.0 for v in w.values()) >= 2]
    assert len(graded) == len(ticks)                                  # never one-hot
    assert all(abs(sum(w.values()) - 1.0) < 1e-9 for w in graded)
    assert max(max(w.values()) for w in graded) < 0.9

    bank = BehaviourBank(seed=SEED, controller='mix')
    blended = 0
    for t in ticks:
        cmd = bank.step(frames[t], selections[t])
        assert (cmd.v, cmd.omega) == commands[t], t  # the node's command is the core's blend
        heaviest = max(selections[t], key=selections[t].get)
        v, omega, _ = bank.last_outputs[heaviest]
        blended += abs(v - cmd.v) + abs(omega - cmd.omega) > 0.02
    assert blended > 0.5 * len(ticks)  # not the heaviest behaviour alone
    assert np.hypot(*np.diff([[f.x, f.y] for f in (frames[ticks[0]], frames[ticks[-1]])],
                             axis=0)[0]) > 0.05
