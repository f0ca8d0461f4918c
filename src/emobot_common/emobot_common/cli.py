"""Small shared pieces of the command-line tools."""
import os
import signal
import sys

EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE
"""What a shell reports for a filter whose reader went away (`yes | head`)."""


def writing_to_stdout(main):
    """Run a tool's main(); when the reader of stdout goes away (`matrix_dump | head`) stop
    quietly, as a Unix filter does, instead of printing a BrokenPipeError traceback."""
    try:
        code = main()
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        # Python would try to flush stdout again at exit and complain: point it at /dev/null.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
