"""Starting node processes, watching them, and stopping them all.

Each node runs in a process group of its own, with its output in a log file, so
that a Ctrl-C in the terminal reaches the supervisor only and the supervisor
decides the order of shutdown: SIGINT to every node (the sensor source first,
the recorder last, so the bag holds everything up to the end), then SIGKILL
for any still alive after the grace period. Nothing is left behind.
"""
import os
import shutil
import signal
import subprocess
import time


def find_executable(package: str, executable: str) -> str:
    """What `ros2 run` executes: <prefix>/lib/<package>/<executable> on AMENT_PREFIX_PATH."""
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    for prefix in prefixes:
        path = os.path.join(prefix, 'lib', package, executable)
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    raise FileNotFoundError(
        f"no executable '{executable}' of package '{package}' on AMENT_PREFIX_PATH "
        f"(is the workspace built and install/setup.bash sourced?)")


def command_for(package: str, executable: str, args: list) -> list:
    if shutil.which('ros2'):
        return ['ros2', 'run', package, executable] + list(args)
    return [find_executable(package, executable)] + list(args)


class Process:
    def __init__(self, name: str, argv: list, log_path: str, env: dict, pass_fds=()):
        self.name = name
        self.argv = argv
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.popen = subprocess.Popen(argv, stdout=self._log, stderr=subprocess.STDOUT,
                                      stdin=subprocess.DEVNULL, env=env, start_new_session=True,
                                      pass_fds=tuple(pass_fds))
        self.killed = False

    @property
    def returncode(self):
        return self.popen.poll()

    def signal(self, sig):
        try:
            os.killpg(self.popen.pid, sig)
        except ProcessLookupError:
            pass

    def reap(self):
        """After the main process ended, make sure nothing of its group is left
        (e.g. under `ros2 run`)."""
        self.signal(signal.SIGKILL)
        self._log.close()

    def log_tail(self, lines: int = 15) -> str:
        try:
            with open(self.log_path, 'rb') as stream:
                text = stream.read().decode('utf-8', 'replace')
        except OSError:
            return ''
        return '\n'.join(text.splitlines()[-lines:])


class Supervisor:
    def __init__(self, env: dict, log_dir: str, report, pass_fds=()):
        self.env = env
        self.log_dir = log_dir
        self.report = report
        self.pass_fds = tuple(pass_fds)
        self.processes = []

    def start(self, name: str, argv: list) -> Process:
        process = Process(name, argv, os.path.join(self.log_dir, f'{name}.log'),
                          self.env, self.pass_fds)
        self.processes.append(process)
        self.report(f'started {name} (pid {process.popen.pid}): {" ".join(argv)}')
        return process

    def first_exited(self, skip=()):
        for process in self.processes:
            if process.returncode is not None and process not in skip:
                return process
        return None

    def stop(self, order, grace: float) -> None:
        """SIGINT in `order` (names; the rest after), one at a time;
        SIGKILL after `grace` seconds each."""
        ranked = sorted(self.processes,
                        key=lambda p: order.index(p.name) if p.name in order else len(order))
        for process in ranked:
            if process.returncode is None:
                process.signal(signal.SIGINT)
                deadline = time.monotonic() + grace
                while process.returncode is None and time.monotonic() < deadline:
                    time.sleep(0.05)
            if process.returncode is None:
                self.report(
                    f'{process.name} did not stop within {grace:.0f} s of SIGINT: sending SIGKILL')
                process.killed = True
                process.signal(signal.SIGKILL)
                process.popen.wait()
            process.reap()
