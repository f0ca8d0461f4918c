"""The master side of a pseudo-terminal, for driving a keyboard node (teleop_reward) in a test."""
import os
import select


class Terminal:
    def __init__(self, master):
        self.master, self.text = master, ''

    def read(self):
        while select.select([self.master], [], [], 0)[0]:
            try:
                chunk = os.read(self.master, 4096)
            except OSError:
                return self.text
            if not chunk:
                break
            self.text += chunk.decode(errors='replace')
        return self.text

    def write(self, keys):
        os.write(self.master, keys.encode())
