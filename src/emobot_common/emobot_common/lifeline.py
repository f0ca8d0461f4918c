"""A node dies with the runner that started it.

Each node of `scripts/emobot run` is a process of its own, in a session of its
own (so that a Ctrl-C in the terminal reaches only the runner). If the runner
itself is killed (SIGKILL, a crash, an OOM kill) nobody would stop the nodes,
and with the hardware driver the robot would go on being commanded. So the
runner puts its pid into each node's environment (RUNNER_PID_ENV), and the
shared node main (emobot_common.ros.spin.run_node) calls watch_runner(): a
daemon thread that waits on a pidfd of the runner and, when the runner is gone,
sends this process SIGINT, so that the node stops exactly as on Ctrl-C (the
recorder takes what is queued and closes its bag; the driver commands zero
speeds). A node still alive `grace` seconds later is killed.

A pidfd (Linux >= 5.3) names one process, not a pid number that could be
reused; where it is missing the thread polls the pid instead. The watch works
whatever sits between the runner and the node (e.g. `ros2 run`'s own process),
unlike a parent-death signal, which follows the direct parent only.
"""
import os
import select
import signal
import sys
import threading
import time

from emobot_common import pids

RUNNER_PID_ENV = 'EMOBOT_RUNNER_PID'
RUNNER_GRACE_ENV = 'EMOBOT_RUNNER_GRACE'
DEFAULT_GRACE = 10.0
POLL_PERIOD = 0.2
"""Seconds between looks at the runner's pid where no pidfd can be had."""


def _wait_for_exit(pid: int, pidfd) -> None:
    if pidfd is None:
        while pids.alive(pid):
            time.sleep(POLL_PERIOD)
        return
    poller = select.poll()
    poller.register(pidfd, select.POLLIN)
    while not poller.poll():
        pass


def _stop_self(pid: int, grace: float, name: str) -> None:
    try:
        print(f'[{name}] the runner (pid {pid}) is gone: stopping as on SIGINT', file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(grace)
    try:
        print(f'[{name}] still running {grace:g} s after the runner died: SIGKILL', file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass
    os.kill(os.getpid(), signal.SIGKILL)


def runner_of(environ) -> tuple:
    """(pid, grace) from the environment a runner gave this process, or (None, None)."""
    text = environ.get(RUNNER_PID_ENV, '').strip()
    if not text:
        return None, None
    try:
        pid = int(text)
        grace = float(environ.get(RUNNER_GRACE_ENV, DEFAULT_GRACE))
    except ValueError:
        raise ValueError(f'{RUNNER_PID_ENV}={text!r} / {RUNNER_GRACE_ENV}: expected a pid and seconds') from None
    if pid <= 0 or not grace >= 0.0:
        raise ValueError(f'{RUNNER_PID_ENV}={pid}, {RUNNER_GRACE_ENV}={grace}: out of range')
    return pid, grace


def watch_runner(name: str, environ=None):
    """Start the watch if this process was started by a runner; returns the thread (or None).

    A runner that is already gone stops the process at once (through the same SIGINT).
    """
    pid, grace = runner_of(os.environ if environ is None else environ)
    if pid is None:
        return None
    pidfd = None
    if hasattr(os, 'pidfd_open'):
        try:
            pidfd = os.pidfd_open(pid)
        except ProcessLookupError:
            pidfd = None            # gone already: _wait_for_exit returns at once
        except OSError:
            pidfd = None            # no pidfd support: poll
    thread = threading.Thread(target=lambda: (_wait_for_exit(pid, pidfd), _stop_self(pid, grace, name)),
                              name='emobot-lifeline', daemon=True)
    thread.start()
    return thread
