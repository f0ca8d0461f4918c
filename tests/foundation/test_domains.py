"""Domain leases (emobot_bringup.domains): safe range, domain_coordinator's ports, explicit ids."""
import os
import socket
import subprocess
import sys
import time

import pytest

from emobot_bringup import domains
from emobot_bringup.domains import DomainBusy, DomainLease

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HOLD = ('import sys, time; sys.path[:0] = sys.argv[2:]\n'
        'from emobot_bringup.domains import DomainLease\n'
        'with DomainLease(int(sys.argv[1])):\n'
        '    print("held", flush=True); time.sleep(60)\n')


def test_a_lease_is_in_the_range_ros_documents_as_safe_and_reserves_the_coordinator_port():
    with DomainLease() as domain_id:
        assert domains.FIRST <= domain_id <= domains.LAST <= domains.SAFE_MAX and domain_id != 0
        probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        with pytest.raises(OSError):            # domain_coordinator would see the domain as taken
            probe.bind(('', domains.COORDINATOR_PORT_BASE + domain_id))
        probe.close()


def test_a_domain_whose_coordinator_port_is_taken_is_not_leased(monkeypatch):
    taken = []
    with DomainLease() as first:
        pass
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.bind(('', domains.COORDINATOR_PORT_BASE + first))     # as domain_coordinator does
        monkeypatch.setattr(domains.random, 'shuffle',
                            lambda ids: ids.sort(key=lambda i: i != first))
        with DomainLease() as domain_id:
            taken.append(domain_id)
    finally:
        sock.close()
    assert taken and taken[0] != first


def test_an_explicit_domain_held_by_another_process_is_refused_naming_it():
    with DomainLease() as domain_id:
        pass
    paths = [os.path.join(ROOT, 'src', p) for p in ('emobot_bringup', 'emobot_common')]
    holder = subprocess.Popen(
        [sys.executable, '-c', HOLD, str(domain_id), *paths], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        with pytest.raises(DomainBusy, match=rf'ROS_DOMAIN_ID {domain_id} is in use by another '
                                             rf'run on this machine \(pid {holder.pid} '):
            with DomainLease(domain_id):
                pass
    finally:
        holder.kill()
        holder.wait()
    deadline = time.monotonic() + 10
    while True:                                 # the kernel drops the lock with its holder
        try:
            with DomainLease(domain_id) as again:
                assert again == domain_id
            break
        except DomainBusy:
            assert time.monotonic() < deadline
            time.sleep(0.1)


def test_an_explicit_domain_out_of_range_is_refused():
    with pytest.raises(ValueError, match='0..232'):
        DomainLease(233)


def test_the_parts_of_a_split_graph_share_a_domain_that_a_whole_run_cannot_take():
    with DomainLease() as domain_id:
        pass
    with (DomainLease(domain_id, shared=True) as first,
          DomainLease(domain_id, shared=True) as second):
        assert first == second == domain_id
        with pytest.raises(DomainBusy,
                           match=rf'ROS_DOMAIN_ID {domain_id} is in use by another run'):
            with DomainLease(domain_id):
                pass
    with DomainLease(domain_id):
        with pytest.raises(DomainBusy, match='in use by a run of the whole graph.*--nodes'):
            with DomainLease(domain_id, shared=True):
                pass
    with pytest.raises(ValueError, match='explicit domain'):
        DomainLease(shared=True)
