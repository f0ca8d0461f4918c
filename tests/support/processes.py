"""Finding the processes a run left behind, by the ROS_LOG_DIR the runner gave them."""
import os


def processes_with_env(key: str, value: str) -> list:
    found = []
    wanted = f'{key}={value}'.encode()
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            with open(f'/proc/{entry}/environ', 'rb') as stream:
                if wanted in stream.read().split(b'\0'):
                    found.append(int(entry))
        except OSError:
            continue
    return found


def leftovers(run_dir) -> list:
    """The processes of a run still alive, found by the ROS_LOG_DIR the runner gave them."""
    return processes_with_env('ROS_LOG_DIR', os.path.join(str(run_dir), 'ros_log'))


def pid_of(run_dir, executable: str) -> int:
    """The pid of the process of a run that runs one installed executable."""
    for pid in leftovers(run_dir):
        try:
            with open(f'/proc/{pid}/cmdline', 'rb') as stream:
                argv = stream.read().split(b'\0')
        except OSError:
            continue
        if any(arg.endswith(b'/' + executable.encode()) for arg in argv[:2]):
            return pid
    raise AssertionError(f'no process runs {executable}')
