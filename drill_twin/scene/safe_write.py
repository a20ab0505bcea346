"""Write outputs without ever losing or deleting what the command did not create: a temporary file next to
the target, renamed over it only once complete. On failure only the temporary file is removed, so an
existing file (or a device node such as /dev/full) at the target is never touched."""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from drill_twin.errors import InputError
from drill_twin.scene.input_gate import output_path


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, option: str = "--out"):
    """`with atomic_output(p) as tmp:` write to `tmp` (a Path); on success it replaces `p`, on any error
    the temporary file is removed and `p` stays as it was. OSError (e.g. a full disk) -> InputError."""
    path = output_path(path, option)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent if str(path.parent) else ".")
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(f"{option} {path}: cannot write ({exc.strerror or exc})") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


__all__ = ["atomic_output"]
