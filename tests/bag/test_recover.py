"""bag_recover on files cut where a killed writer could have left them."""
import os
import shutil

from mcap.reader import make_reader
import pytest

from emobot_bag import recover
from emobot_bag.bag import BagError
import test_bag_writer as w

N = 300


@pytest.fixture
def complete(tmp_path):
    bag = tmp_path / 'run'
    w.write_bag(bag, N, chunk_size=1024)
    with open(bag / 'run_0.mcap', 'rb') as handle:
        chunks = make_reader(handle).get_summary().chunk_indexes
    return bag, sorted(chunks, key=lambda c: c.chunk_start_offset)


def cut_copy(tmp_path, bag, size):
    """A copy of the bag as a writer killed after `size` bytes leaves it (no metadata.yaml)."""
    killed = tmp_path / 'killed'
    shutil.copytree(bag, killed)
    os.remove(killed / 'metadata.yaml')
    with open(killed / 'run_0.mcap', 'r+b') as handle:
        handle.truncate(size)
    return killed


def expected_messages(chunks, size):
    """Messages the complete chunks hold: each message has its own log time, in write order."""
    complete = [c for c in chunks if c.chunk_start_offset + c.chunk_length <= size]
    if not complete:
        return 0
    last = max(c.message_end_time for c in complete)
    return sum(1 for k in range(N)
               for t in (1_000_000_000 + k * 50_000_000, 1_000_000_000 + k * 50_000_000 + 1)
               if t <= last)


@pytest.mark.parametrize('where', ['inside the 3rd chunk', 'after the 5th chunk', 'in the summary',
                                   'in the header'])
def test_recovery_keeps_every_message_of_the_complete_chunks(tmp_path, complete, where):
    bag, chunks = complete
    size = {'inside the 3rd chunk': chunks[2].chunk_start_offset + chunks[2].chunk_length // 2,
            'after the 5th chunk': chunks[4].chunk_start_offset + chunks[4].chunk_length,
            'in the summary': os.path.getsize(bag / 'run_0.mcap') - 40,
            'in the header': 20}[where]
    killed = cut_copy(tmp_path, bag, size)
    meta, rewritten = recover.recover(str(killed))
    assert rewritten == ['run_0.mcap']
    expected = expected_messages(chunks, size)
    assert meta['message_count'] == expected
    _, counts = w.harness.read_with_rosbags(killed)
    by_mcap, summary_counts, _, _ = w.harness.read_with_mcap(str(killed))
    assert sum(counts.values()) == sum(summary_counts.values()) == expected
    texts = [m.data for m in by_mcap.get('/text', [])]
    assert texts == [f'm{k}' for k in range(len(texts))]
    assert os.path.getsize(killed / 'run_0.mcap.broken') == size


def test_a_complete_bag_is_left_alone(tmp_path, complete):
    bag, _ = complete
    before = (bag / 'run_0.mcap').read_bytes()
    meta, rewritten = recover.recover(str(bag))
    assert rewritten == [] and meta['message_count'] == 2 * N
    assert (bag / 'run_0.mcap').read_bytes() == before


def test_only_the_broken_file_of_a_split_bag_is_rewritten(tmp_path):
    bag = tmp_path / 'run'
    meta = w.write_bag(bag, N, chunk_size=1024, split_size=6000)
    last = meta['relative_file_paths'][-1]
    os.remove(bag / 'metadata.yaml')
    with open(bag / last, 'r+b') as handle:
        handle.truncate(os.path.getsize(bag / last) // 2)
    recovered, rewritten = recover.recover(str(bag))
    assert rewritten == [last]
    assert recovered['relative_file_paths'] == meta['relative_file_paths']
    assert ([f['message_count'] for f in recovered['files'][:-1]]
            == [f['message_count'] for f in meta['files'][:-1]])
    _, counts = w.harness.read_with_rosbags(bag)
    assert sum(counts.values()) == recovered['message_count'] < meta['message_count']


def test_not_a_bag_is_a_clear_error(tmp_path, capsys):
    with pytest.raises(BagError, match='no .mcap files'):
        recover.recover(str(tmp_path))
    assert recover.main([str(tmp_path / 'missing')]) == 1
    assert 'not a directory' in capsys.readouterr().err
