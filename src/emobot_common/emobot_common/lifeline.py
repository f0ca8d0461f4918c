"""A node dies with the runner that started it.

Each node of `scripts/emobot run` is a process of its own, in a session of its
own (so that a Ctrl-C in the terminal reaches only the runner). If the runner
itself is killed (SIGKILL, a crash, an OOM kill) nobody would stop the nodes,
and with the hardware driver the robot would go on being commanded. So the
runner puts its pid into each node's environment (RUNNER_PID_ENV), and the
shared node main (emobot_common.ros.spin.run_node) calls watch_runner(): a
daemon thread that waits on a pidfd of the runner and, when the runner is gone,
sends this process SIGINT once the node spins (run_node arms it then), so that
the node stops exactly as on Ctrl-C (the recorder takes what is queued and
closes its bag; the driver commands zero speeds). A process still alive `grace`
seconds after the runner's end is killed.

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


def _say(name: str, text: str) -> None:
    try:
        print(f'[{name}] {text}', file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def _stop_self(pid: int, grace: float, name: str, armed: threading.Event) -> None:
    """SIGINT once the node spins (a signal while it is still being built would break that),
    SIGKILL `grace` seconds after the runner's end if the process is still there."""
    gone_at = time.monotonic()
    if armed.wait(grace):
        _say(name, f'the runner (pid {pid}) is gone: stopping as on SIGINT')
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(max(0.0, grace - (time.monotonic() - gone_at)))
    _say(name, f'still running {grace:g} s after the runner (pid {pid}) ended: SIGKILL')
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
        raise ValueError(f'{RUNNER_PID_ENV}={text!r} / {RUNNER_GRACE_ENV}: '
                         'expected a pid and seconds') from None
    if pid <= 0 or not grace >= 0.0:
        raise ValueError(f'{RUNNER_PID_ENV}={pid}, {RUNNER_GRACE_ENV}={grace}: out of range')
    return pid, grace


class Lifeline:
    """The watch of one process: arm() once the node spins, so that its SIGINT meets the node's
    handlers (a runner already gone at start is handled then)."""

    def __init__(self, pid: int, grace: float, name: str):
        self.pid, self.grace = pid, grace
        self._armed = threading.Event()
        pidfd = None
        if hasattr(os, 'pidfd_open'):
            try:
                pidfd = os.pidfd_open(pid)
            except OSError:  # gone already (then the wait returns at once), or no pidfd: poll
                pidfd = None
        self.thread = threading.Thread(target=self._watch, args=(pidfd, name),
                                       name='emobot-lifeline', daemon=True)
        self.thread.start()

    def _watch(self, pidfd, name):
        _wait_for_exit(self.pid, pidfd)
        _stop_self(self.pid, self.grace, name, self._armed)

    def arm(self):
        self._armed.set()


def watch_runner(name: str, environ=None):
    """Start the watch if this process was started by a runner:
    a Lifeline (or None without a runner).

    A runner that is already gone stops the process as soon as it is armed.
    """
    pid, grace = runner_of(os.environ if environ is None else environ)
    if pid is None:
        return None
    return Lifeline(pid, grace, name)
