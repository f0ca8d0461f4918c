"""Hands out ROS_DOMAIN_IDs so that concurrent runs and tests never share one.

A domain is claimed with an exclusive lock on a file under /tmp; the lock goes
away with the process, so a crashed test never leaks its domain.
"""
import fcntl
import os
import random

LOCK_DIR = '/tmp/emobot-domains'
FIRST, LAST = 101, 200   # clear of 0, the domain a user picks by hand with --domain-id


class DomainLease:
    """`with DomainLease() as domain_id:` holds a free domain id for the block."""

    def __enter__(self) -> int:
        os.makedirs(LOCK_DIR, exist_ok=True)
        candidates = list(range(FIRST, LAST + 1))
        random.shuffle(candidates)
        for domain_id in candidates:
            handle = open(os.path.join(LOCK_DIR, f'{domain_id}.lock'), 'w')
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                handle.close()
                continue
            self._handle = handle
            return domain_id
        raise RuntimeError(f'no free ROS_DOMAIN_ID in {FIRST}-{LAST}')

    def __exit__(self, *exc):
        self._handle.close()
        return False
