"""The keys of teleop_reward, the human trainer's terminal (paper §5.5, §6.3).

In the style of teleop_twist_keyboard: one key rewards, one punishes, two more
change the size of what the next key press sends, and the screen always shows the
current sizes and the behaviour being judged. This module holds the key map and
the texts; teleop_reward_node.py reads the terminal and publishes.
"""
from dataclasses import dataclass

REWARD_KEYS = {'r': +1.0, '+': +1.0, 'p': -1.0, '-': -1.0}
SIZE_KEYS = {'q': 1.1, 'z': 1 / 1.1}


@dataclass
class RewardKeys:
    size: float = 1.0
    bound: float = 10.0

    def __post_init__(self):
        if not 0.0 < self.size <= self.bound:
            raise ValueError(f'reward size must be in (0, {self.bound}], got {self.size}')

    def handle(self, key: str):
        """(reward to publish or None, line to show) for one key press."""
        if key in REWARD_KEYS:
            value = REWARD_KEYS[key] * self.size
            return value, f'{"reward" if value > 0 else "punish"} {value:+.2f}'
        if key in SIZE_KEYS:
            self.size = min(self.bound, max(0.01, self.size * SIZE_KEYS[key]))
            return None, self.sizes()
        return None, None

    def sizes(self) -> str:
        return f'currently: reward +{self.size:.2f}  punishment -{self.size:.2f}'


def banner(keys: RewardKeys) -> str:
    return '\n'.join([
        'Reward the robot for what it is doing, or punish it, and publish it on "reward"',
        '---------------------------',
        '   r or +  : reward',
        '   p or -  : punishment',
        '   q / z   : increase / decrease the size by 10%',
        '   Ctrl-C  : quit',
        '',
        keys.sizes(),
    ])


def judging(behaviour: str) -> str:
    return f'judging: {behaviour}'
