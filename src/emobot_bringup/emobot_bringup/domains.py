"""Hands out ROS_DOMAIN_IDs so that concurrent runs and tests never share one.

A domain is claimed with an exclusive lock on /tmp/emobot-domains/<id>.lock
(flock), which the kernel drops when the last process holding it ends, so a
crashed run or test never leaks its domain. The holder writes its pid into the
file, so that a refusal can say who has the domain.

- DomainLease() leases a free domain in FIRST..LAST: inside the range ROS 2
  documents as safe on Linux (0-101: the ports of higher ids reach into the
  ephemeral ports the kernel hands out), clear of 0, the default every ROS 2
  process uses. A lease also binds TCP port 32768 + id on this host, the
  reservation of ROS 2's `domain_coordinator` (which hands out 1-100 the same
  way), so tests using that package and EMOBOT runs keep out of each other's
  domains.
- DomainLease(N) claims the explicit domain N (`--domain-id N`) the same way,
  and raises DomainBusy when another run holds it. The one exception is a
  domain held by an ancestor of this process (a test or a benchmark that leased
  a domain and starts a run on it): the run then takes `<id>.run.lock` too, so
  that still only one run is on the domain.

- DomainLease(N, shared=True) is the claim of a run of a part of the graph
  (`run --nodes`): the parts meet on one domain, so their locks are shared
  (flock LOCK_SH), and a whole run, which locks exclusively, is refused while a
  part is on the domain, as a part is while a whole run is.

The lock's file descriptor can be handed to child processes (fileno()): the
runner gives it to its nodes, so that the domain stays claimed until the last
process of the graph is gone, even when the runner itself was killed.
"""
import fcntl
import os
import random
import socket

LOCK_DIR = '/tmp/emobot-domains'
FIRST, LAST = 1, 100
SAFE_MAX = 101              # the highest id ROS 2 documents as safe on Linux
MAX_ID = 232                # the highest id whose DDS ports fit in 16 bits
COORDINATOR_PORT_BASE = 32768
"""domain_coordinator's reservation of domain N: TCP port 32768 + N bound on this host."""


class DomainBusy(Exception):
    """An explicit domain that another run holds; the message says who."""


def _lock_path(name: str) -> str:
    return os.path.join(LOCK_DIR, name)


def _open_lock(name: str):
    os.makedirs(LOCK_DIR, exist_ok=True)
    fd = os.open(_lock_path(name), os.O_RDWR | os.O_CREAT, 0o666)
    return os.fdopen(fd, 'r+')


def _try_lock(handle, shared=False) -> bool:
    try:
        fcntl.flock(handle, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
    except OSError:
        return False
    handle.seek(0)
    handle.truncate()
    handle.write(f'{os.getpid()}\n')
    handle.flush()
    return True


def _holder(handle):
    handle.seek(0)
    text = handle.readline().strip()
    return int(text) if text.isdigit() else None


def _parent_of(pid: int):
    try:
        with open(f'/proc/{pid}/stat') as stream:
            return int(stream.read().rsplit(')', 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return None


def is_ancestor(pid: int) -> bool:
    """Whether `pid` is this process's parent, grandparent, ..."""
    current = os.getppid()
    while current and current > 1:
        if current == pid:
            return True
        current = _parent_of(current)
    return False


def describe(pid) -> str:
    if pid is None:
        return 'an unknown process'
    try:
        with open(f'/proc/{pid}/cmdline', 'rb') as stream:
            command = stream.read().replace(b'\0', b' ').decode('utf-8', 'replace').strip()
        return f'pid {pid} ({command[:120]})'
    except OSError:
        return f'pid {pid}, which has ended (processes it started still hold the domain)'


def _reserve_coordinator_port(domain_id: int):
    """Bind domain_coordinator's port for the domain; None when someone has it."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.bind(('', COORDINATOR_PORT_BASE + domain_id))
    except OSError:
        sock.close()
        return None
    return sock


class DomainLease:
    """`with DomainLease() as domain_id:` holds a free domain for the block;
    `with DomainLease(n) as domain_id:` holds domain n or raises DomainBusy."""

    def __init__(self, domain_id=None, shared=False):
        if domain_id is not None and not 0 <= domain_id <= MAX_ID:
            raise ValueError(f'ROS_DOMAIN_ID must be in 0..{MAX_ID}, not {domain_id}')
        if shared and domain_id is None:
            raise ValueError('a shared lease is of an explicit domain')
        self.requested = domain_id
        self.shared = shared
        self.inherited = False      # held by an ancestor that started this run
        self._handles = []
        self._socket = None

    def fileno(self) -> int:
        """The descriptor of the lock that makes this process's claim (for child processes)."""
        return self._handles[-1].fileno()

    def __enter__(self) -> int:
        if self.requested is not None:
            return self._claim_explicit(self.requested)
        candidates = list(range(FIRST, LAST + 1))
        random.shuffle(candidates)
        for domain_id in candidates:
            handle = _open_lock(f'{domain_id}.lock')
            if not _try_lock(handle):
                handle.close()
                continue
            sock = _reserve_coordinator_port(domain_id)
            if sock is None:                # domain_coordinator (or anyone) has the port
                handle.close()
                continue
            self._handles, self._socket = [handle], sock
            return domain_id
        raise RuntimeError(f'no free ROS_DOMAIN_ID in {FIRST}-{LAST}')

    def _claim_explicit(self, domain_id: int) -> int:
        handle = _open_lock(f'{domain_id}.lock')
        if _try_lock(handle, self.shared):
            self._handles = [handle]
            # best effort: the id is the user's choice
            self._socket = _reserve_coordinator_port(domain_id)
            return domain_id
        holder = _holder(handle)
        if holder is None or not is_ancestor(holder):
            handle.close()
            if self.shared:
                raise DomainBusy(f'ROS_DOMAIN_ID {domain_id} is in use by a run of the whole '
                                 f'graph on this machine ({describe(holder)}); a part of the '
                                 'graph (--nodes) would merge into it: give another --domain-id')
            raise DomainBusy(f'ROS_DOMAIN_ID {domain_id} is in use by another run on this '
                             f'machine ({describe(holder)}); two runs on one domain would '
                             'merge into one graph: give another --domain-id, or none to '
                             'lease a free one')
        handle.close()
        run_lock = _open_lock(f'{domain_id}.run.lock')
        if not _try_lock(run_lock, self.shared):
            other = _holder(run_lock)
            run_lock.close()
            raise DomainBusy(f'ROS_DOMAIN_ID {domain_id} (leased by {describe(holder)}) already '
                             f'has a run ({describe(other)})')
        self._handles = [run_lock]
        self.inherited = True
        return domain_id

    def __exit__(self, *exc):
        for handle in self._handles:
            handle.close()
        self._handles = []
        if self._socket is not None:
            self._socket.close()
            self._socket = None
        return False
