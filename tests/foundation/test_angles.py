"""emobot_common.angles: the one angle wrap of the project."""
import math

import pytest

from emobot_common.angles import wrap_angle


@pytest.mark.parametrize('angle, wrapped', [
    (0.3, 0.3), (-0.3, -0.3), (1.5 * math.pi, -0.5 * math.pi), (-1.5 * math.pi, 0.5 * math.pi),
    (0.3 + 4 * math.pi, 0.3), (-2.5 * math.pi, -0.5 * math.pi)])
def test_an_angle_is_wrapped_into_minus_pi_to_pi(angle, wrapped):
    assert wrap_angle(angle) == pytest.approx(wrapped, abs=1e-12)
