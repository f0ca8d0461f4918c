"""The terminal loop of the keyboard nodes (teleop_reward, teleop_keyboard).

As teleop_twist_keyboard does, the terminal is put in raw mode (so Ctrl-C arrives as a
key and quits cleanly) and restored on exit; keys are also read from a pipe. Between
keys the node is spun, so its subscriptions and timers run. Lines are written with
`show`, which ends them with CR LF (a raw terminal does not return the carriage).
"""
import os
import select
import sys
import termios
import tty

import rclpy

QUIT_KEYS = ('\x03', '\x04')      # Ctrl-C, Ctrl-D
POLL = 0.05
"""s a key is waited for between two spins of the node."""


def show(line: str) -> None:
    sys.stdout.write(line.replace('\n', '\r\n') + '\r\n')
    sys.stdout.flush()


def run_keyboard(name: str, make_node, banner, args=None) -> None:
    """init, build the node (`make_node(show)`), show `banner(node)`, then feed each key to
    `node.key(key)` until Ctrl-C, Ctrl-D or the end of the input; exits 0, or 1 with one line for a
    bad setting (ValueError)."""
    rclpy.init(args=args)
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd) if os.isatty(fd) else None
    node = None
    code = 0
    try:
        node = make_node(show)
        show(banner(node))
        if saved is not None:
            tty.setraw(fd)
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.0)
            ready, _, _ = select.select([fd], [], [], POLL)
            if not ready:
                continue
            key = os.read(fd, 1).decode(errors='replace')
            if not key or key in QUIT_KEYS:
                break
            node.key(key)
    except KeyboardInterrupt:
        pass
    except ValueError as exc:
        print(f'[{name}] error: {exc}', file=sys.stderr, flush=True)
        code = 1
    finally:
        if saved is not None:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        if node is not None:
            if hasattr(node, 'close'):
                node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)
