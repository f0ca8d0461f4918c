"""Infrared counts -> metres (REP 117 conventions), light gains, and the file checks."""
import math

import numpy as np
import pytest
import yaml

from emobot_driver.calibration import default_calibration_path, load_calibration
from emobot_driver.protocol import IR_FAULT

CAL = load_calibration()


def counts(volts):
    return volts / CAL.adc_vref * CAL.adc_max


def test_the_table_points_come_back_as_their_distances():
    got = CAL.ir_ranges(counts(CAL.volts))
    assert np.allclose(got, CAL.distances, rtol=1e-9)


def test_the_default_curve_is_the_documented_gp2y0a21():
    # Spot values of the data sheet curve (docs/driver.md): 2.3 V at 10 cm, 0.41 V at 80 cm.
    assert CAL.ir_ranges([counts(2.30)])[0] == pytest.approx(0.10)
    assert CAL.ir_ranges([counts(0.41)])[0] == pytest.approx(0.80)
    assert CAL.ir_ranges([counts(0.93)])[0] == pytest.approx(0.30)


def test_between_points_it_interpolates_in_inverse_distance():
    # Halfway in volts between 0.40 m and 0.50 m lies nearer 0.40 m than the linear midpoint.
    mid = CAL.ir_ranges([counts((0.74 + 0.61) / 2)])[0]
    assert mid == pytest.approx(1 / ((1 / 0.40 + 1 / 0.50) / 2))
    assert 0.40 < mid < 0.45


def test_distance_falls_monotonically_with_counts():
    raw = np.arange(int(counts(0.42)), int(counts(2.29)))
    got = CAL.ir_ranges(raw)
    assert np.all(np.isfinite(got))
    assert np.all(np.diff(got) <= 0)


def test_outside_the_reliable_range_the_rep117_infinities():
    got = CAL.ir_ranges([counts(0.30), 0, counts(2.8), CAL.adc_max])
    assert got[0] == got[1] == math.inf          # nothing within max_range
    assert got[2] == got[3] == -math.inf         # closer than min_range


def test_fault_marker_and_impossible_counts_are_nan():
    got = CAL.ir_ranges([IR_FAULT, CAL.adc_max + 1, counts(1.0)])
    assert math.isnan(got[0]) and math.isnan(got[1]) and math.isfinite(got[2])


def test_light_and_encoder_sections():
    assert CAL.light_right.lux(120) == pytest.approx(120.0)
    assert CAL.counts_per_metre > 0 and CAL.track_width_factor >= 1.0


def write(tmp_path, mutate):
    with open(default_calibration_path()) as stream:
        doc = yaml.safe_load(stream)
    mutate(doc)
    path = tmp_path / 'cal.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.mark.parametrize('mutate, field', [
    (lambda d: d['infrared'].pop('curve'), 'infrared.curve'),
    (lambda d: d['infrared']['curve'][3].update(volts='high'), r'infrared.curve\[3\].volts'),
    (lambda d: d['infrared']['curve'][3].update(volts=3.0), 'volts strictly decrease'),
    (lambda d: d['infrared']['curve'].pop(), 'must cover the reliable range'),
    (lambda d: d['infrared'].update(adc_bits=0), 'infrared.adc_bits'),
    (lambda d: d['encoders'].update(counts_per_metre=float('nan')), 'encoders.counts_per_metre'),
    (lambda d: d['light'].pop('ceiling'), 'light.ceiling'),
    (lambda d: d['infrared']['curve'].__setitem__(0, [0.1, 2.3]), r'infrared.curve\[0\]'),
])
def test_a_malformed_file_is_refused_naming_file_and_field(tmp_path, mutate, field):
    path = write(tmp_path, mutate)
    with pytest.raises(ValueError, match=field) as info:
        load_calibration(path)
    assert path in str(info.value)


def test_unreadable_and_non_yaml_files_are_refused(tmp_path):
    with pytest.raises(ValueError, match='cannot read'):
        load_calibration(str(tmp_path / 'missing.yaml'))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('infrared: [unclosed')
    with pytest.raises(ValueError, match='not valid YAML'):
        load_calibration(str(bad))


def test_the_documented_curve_is_the_shipped_one():
    """docs/driver.md once listed 5 of calibration.yaml's 10 points."""
    import os

    import yaml
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    with open(os.path.join(root, 'src', 'emobot_driver', 'emobot_driver',
                           'calibration.yaml')) as stream:
        curve = yaml.safe_load(stream)['infrared']['curve']
    with open(os.path.join(root, 'docs', 'driver.md')) as stream:
        doc = ' '.join(stream.read().split())
    assert f'{len(curve)} points' in doc or 'ten points' in doc and len(curve) == 10
    for point in curve:
        assert f'{point["volts"]:.2f} V at {round(point["distance"] * 100)} cm' in doc, point
