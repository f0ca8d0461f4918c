"""The tick protocol's rules (emobot_common.tick_protocol), without DDS: a stage computes each
stamp once from the inputs of that stamp, answers a repeated tick with the same answer, and the
lockstep source repeats, recognises answers by their stamp and paces itself by the recorder."""
import pytest

from emobot_common.tick_protocol import REPEAT, STEP, LockstepSource, TickStage, same_tick


class Calls:
    """A compute function that counts its calls and answers with (stamp, inputs)."""

    def __init__(self):
        self.calls = []

    def __call__(self, stamp, inputs):
        self.calls.append((stamp, dict(inputs)))
        return ('answer', stamp, tuple(sorted(inputs.items())))


def test_a_single_input_stage_computes_each_stamp_once_and_answers_a_repeat_the_same():
    stage, compute = TickStage(('frame',)), Calls()
    first = stage.offer('frame', 0.05, 'f1', compute)
    assert first.stamp == 0.05 and not first.repeat and first.value[0] == 'answer'
    again = stage.offer('frame', 0.05, 'f1 again', compute)
    assert again.repeat and again.value == first.value
    assert len(compute.calls) == 1


def test_lockstep_pairs_by_stamp_whatever_the_arrival_order():
    stage, compute = (TickStage(('ivs', 'virtual', 'contacts'), trigger='ivs', lockstep=True),
                      Calls())
    assert stage.offer('virtual', 0.10, 'v2', compute) is None
    assert stage.offer('ivs', 0.05, 'i1', compute) is None
    assert stage.offer('contacts', 0.05, 'c1', compute) is None
    assert stage.offer('virtual', 0.05, 'v1', compute).stamp == 0.05
    assert compute.calls == [(0.05, {'ivs': 'i1', 'virtual': 'v1', 'contacts': 'c1'})]
    assert stage.offer('contacts', 0.10, 'c2', compute) is None
    assert stage.offer('ivs', 0.10, 'i2', compute).stamp == 0.10
    assert compute.calls[-1] == (0.10, {'ivs': 'i2', 'virtual': 'v2', 'contacts': 'c2'})


def test_real_time_answers_each_trigger_with_the_latest_of_the_others():
    stage, compute = TickStage(('frame', 'selection'), trigger='frame', lockstep=False), Calls()
    stage.offer('frame', 0.0, 'f0', compute)
    assert compute.calls[-1] == (0.0, {'frame': 'f0', 'selection': None})
    assert stage.offer('selection', 0.0, 's0', compute) is None      # no trigger: no answer
    stage.offer('frame', 0.05, 'f1', compute)
    assert compute.calls[-1] == (0.05, {'frame': 'f1', 'selection': 's0'})
    stage.offer('selection', 0.10, 's2', compute)                   # a newer one, before its frame
    stage.offer('frame', 0.10, 'f2', compute)
    assert compute.calls[-1] == (0.10, {'frame': 'f2', 'selection': 's2'})


def test_only_the_trigger_repeats_an_answer():
    stage, compute = TickStage(('frame', 'selection'), trigger='frame'), Calls()
    stage.offer('selection', 1.0, 's', compute)
    stage.offer('frame', 1.0, 'f', compute)
    assert stage.offer('selection', 1.0, 's', compute) is None
    assert stage.offer('frame', 1.0, 'f', compute).repeat
    assert len(compute.calls) == 1


def test_a_late_tick_is_computed_as_time_going_back_or_dropped():
    compute = Calls()
    keeps = TickStage(('frame',))
    keeps.offer('frame', 2.0, 'f', compute)
    assert keeps.offer('frame', 1.0, 'f', compute).stamp == 1.0      # the source restarted
    assert keeps.newest == 1.0
    drops = TickStage(('frame',), drop_late=True)
    drops.offer('frame', 2.0, 'f', compute)
    assert drops.offer('frame', 1.0, 'f', compute) is None
    assert drops.offer('frame', 2.05, 'f', compute).stamp == 2.05


def test_no_answer_is_kept_when_compute_gives_none():
    stage, calls = TickStage(('frame',)), []
    assert stage.offer('frame', 1.0, 'f', lambda s, i: calls.append(s)) is None
    assert stage.offer('frame', 1.0, 'f', lambda s, i: calls.append(s)) is None
    assert calls == [1.0, 1.0] and stage.answer_of(1.0) is None


def test_history_is_bounded():
    stage, compute = TickStage(('a', 'b'), history=2), Calls()
    for k in range(5):
        stage.offer('a', float(k), k, compute)              # never completed
    assert len(stage._pending) == 2
    for k in range(5):
        stage.offer('b', float(k), k, compute)
    assert stage.answer_of(4.0) is not None and stage.answer_of(2.0) is None


@pytest.mark.parametrize('kwargs, message', [
    (dict(streams=()), 'distinct'), (dict(streams=('a', 'a')), 'distinct'),
    (dict(streams=('a',), trigger='b'), 'trigger'), (dict(streams=('a',), history=0), 'history')])
def test_a_bad_stage_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TickStage(**kwargs)


def test_an_unknown_stream_is_refused_by_name():
    with pytest.raises(ValueError, match="unknown stream 'x'"):
        TickStage(('a',)).offer('x', 0.0, None, Calls())


def test_the_source_steps_on_the_answer_to_its_tick_and_ignores_others():
    source = LockstepSource(rate=20.0, answer_timeout=1.0)
    source.published(0.0, now=100.0)
    assert not source.answer(0.05)                      # an answer to some other tick
    assert source.answer(0.0) and source.release(100.1)
    assert not source.answer(0.0)                       # a second answer to the same tick
    source.published(0.05, now=100.2)
    assert source.answer(0.05 + 1e-9)                   # stamps through builtin_interfaces/Time
    assert same_tick(0.05, 0.05 + 1e-9) and not same_tick(0.05, 0.1)


def test_the_source_repeats_a_tick_whose_answer_does_not_come():
    source = LockstepSource(rate=20.0, answer_timeout=1.0)
    source.published(1.0, now=10.0)
    assert source.poll(10.5) is None
    assert source.poll(11.0) == REPEAT and source.repeats == 1
    source.published(1.0, now=11.0)                     # the same tick again
    assert source.poll(12.0) == REPEAT and source.repeats == 2
    source.published(1.0, now=12.0)
    assert source.answer(1.0) and source.release(12.1)
    source.published(1.05, now=12.1)
    assert source.repeats == 0 and source.poll(12.2) is None


def test_pacing_holds_the_next_tick_until_the_recorder_catches_up():
    source = LockstepSource(rate=20.0, answer_timeout=1.0, max_recorder_lag=2,
                            recorder_timeout=5.0)
    source.published(0.0, now=0.0)
    assert source.answer(0.0) and source.release(0.0)       # tick 1 <= -1 + 2: go
    source.published(0.05, now=1.0)
    assert source.answer(0.05) and not source.release(1.0)  # tick 2 > -1 + 2: hold
    assert source.poll(3.0) is None                         # held: no repeat while holding
    assert not source.progress(-0.05, now=3.5)              # nothing new: still held
    assert source.progress(0.0, now=4.0)                    # recorder at tick 0: 2 <= 0 + 2, go
    source.published(0.10, now=4.0)
    assert source.answer(0.10) and not source.release(4.0)  # tick 3 > 0 + 2: hold again
    assert source.poll(8.9) is None                         # silent 4.9 s since its last report
    assert source.poll(9.0) == STEP


def test_a_silent_recorder_ends_pacing_after_its_timeout():
    source = LockstepSource(rate=20.0, answer_timeout=1.0, max_recorder_lag=1,
                            recorder_timeout=5.0)
    source.published(0.0, now=0.0)
    assert source.answer(0.0) and not source.release(0.0)   # tick 1 > -1 + 1: held
    assert source.poll(4.9) is None
    assert source.poll(5.0) == STEP and source.pacing_given_up
    source.published(0.05, now=5.0)
    assert source.answer(0.05) and source.release(5.0)      # no pacing any more


def test_a_stopped_source_awaits_nothing():
    source = LockstepSource(rate=20.0, answer_timeout=1.0)
    source.published(0.0, now=0.0)
    source.stop()
    assert source.poll(10.0) is None and not source.answer(0.0)


def test_a_bad_source_is_refused():
    with pytest.raises(ValueError, match='rate > 0'):
        LockstepSource(rate=0.0, answer_timeout=1.0)
