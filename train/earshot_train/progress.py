"""A one-line progress bar on stderr: long work shows how far it is and what it measures."""

import sys
import time


class ProgressBar:
    def __init__(self, label, total, width=30):
        self.label = label
        self.total = max(1, total)
        self.width = width
        self.start = time.monotonic()
        self.interactive = sys.stderr.isatty()
        self.last_print = 0.0

    def update(self, done, extra=""):
        now = time.monotonic()
        final = done >= self.total
        # Redraw at most 5 times a second, and print a line at most every 30 s when not a tty.
        if not final and now - self.last_print < (0.2 if self.interactive else 30.0):
            return
        self.last_print = now
        fraction = min(1.0, done / self.total)
        filled = int(round(fraction * self.width))
        elapsed = now - self.start
        eta = elapsed / fraction - elapsed if fraction > 0 else 0.0
        line = (f"{self.label} [{'#' * filled}{'.' * (self.width - filled)}] "
                f"{done}/{self.total} {elapsed:.0f}s eta {eta:.0f}s {extra}")
        if self.interactive:
            sys.stderr.write("\r" + line + "\033[K")
            if final:
                sys.stderr.write("\n")
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()
