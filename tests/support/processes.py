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
