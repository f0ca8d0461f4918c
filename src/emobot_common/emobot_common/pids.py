"""Whether a process still exists, by pid
(shared by the runner watch and the temporary-file sweep)."""
import os


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:         # it exists, under another user
        return True
    return True
