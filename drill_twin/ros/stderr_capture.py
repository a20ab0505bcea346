"""Capture what C libraries (SUNDIALS) print on file descriptor 2 and throttle it into diagnostics.

SUNDIALS prints every failed step to stderr from C; under a permanent solver failure that is hundreds of
lines a second. `StderrThrottle` points fd 2 at a pipe; a reader thread passes lines that are not
SUNDIALS' on at once, and of SUNDIALS' lines keeps a count and the last one (for /diagnostics) and
forwards at most one every `period_s`, with the number it held back. Python's own sys.stderr keeps
writing to the original stderr, untouched.
"""
from __future__ import annotations

import os
import re
import sys
import threading
import time

# SUNDIALS 6/7 messages: "[ERROR][rank 0][.../cvode.c:123][CVode] ..." or "[CVODE ERROR]  CVode ..."
SUNDIALS_LINE = re.compile(r"^\s*(\[(ERROR|WARNING)\]\[rank|\[(CVODE|IDA|CVODES|IDAS|KINSOL)[A-Z_ ]*(ERROR|WARNING)\])")


class StderrThrottle:
    def __init__(self, period_s: float = 1.0, pattern=SUNDIALS_LINE):
        self.period_s = float(period_s)
        self.pattern = pattern
        self.count = 0              # SUNDIALS lines seen
        self.suppressed = 0         # of them not forwarded
        self.last = ""              # the last SUNDIALS line
        self._lock = threading.Lock()
        self._last_forward = -1e300
        self._saved = None
        self._thread = None

    def start(self) -> "StderrThrottle":
        try:
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        self._saved = os.dup(2)
        self._py_stderr = sys.stderr
        r, w = os.pipe()
        os.dup2(w, 2)
        os.close(w)
        try:  # Python's stderr keeps writing to the terminal / log, not into the pipe
            sys.stderr = os.fdopen(os.dup(self._saved), "w", buffering=1, errors="backslashreplace")
        except (OSError, ValueError):
            pass
        self._out = os.fdopen(os.dup(self._saved), "wb", buffering=0)
        self._thread = threading.Thread(target=self._pump, args=(r,), name="stderr-throttle", daemon=True)
        self._thread.start()
        return self

    def _pump(self, fd: int) -> None:
        with os.fdopen(fd, "rb", buffering=0) as src:
            buf = b""
            while True:
                data = src.read(65536)
                if not data:
                    break
                buf += data
                *lines, buf = buf.split(b"\n")
                for raw in lines:
                    self._line(raw)
            if buf:
                self._line(buf)

    def _line(self, raw: bytes) -> None:
        text = raw.decode("utf-8", "replace")
        if not self.pattern.match(text):
            self._write(raw + b"\n")
            return
        with self._lock:
            self.count += 1
            self.last = text.strip()[:500]
            now = time.monotonic()
            if now - self._last_forward < self.period_s:
                self.suppressed += 1
                return
            held, self.suppressed = self.suppressed, 0
            self._last_forward = now
        note = f" ({held} similar lines held back)" if held else ""
        self._write(raw + note.encode() + b"\n")

    def _write(self, data: bytes) -> None:
        try:
            self._out.write(data)
        except OSError:
            pass

    def status(self) -> dict:
        with self._lock:
            return {"sundials_messages": self.count, "sundials_last": self.last}

    def stop(self) -> None:
        if self._saved is None:
            return
        os.dup2(self._saved, 2)  # closes the pipe's write end: the reader thread ends
        os.close(self._saved)
        self._saved = None
        if sys.stderr is not self._py_stderr:
            try:
                sys.stderr.close()
            except OSError:
                pass
            sys.stderr = self._py_stderr
        if self._thread is not None:
            self._thread.join(timeout=2)


__all__ = ["StderrThrottle", "SUNDIALS_LINE"]
