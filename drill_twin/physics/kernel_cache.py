"""Keep numba's on-disk kernel cache honest across files.

numba keys a cached kernel on the source file that defines it, yet a kernel that calls njit functions of
other files compiles their code into itself: after an edit (or an upgrade) of those files alone, the cache
would run the old code. `drop_stale_cache` keeps a hash of the dependencies beside the cache and drops the
module's cache index when it changes, so numba recompiles.
"""
from __future__ import annotations

import hashlib
from pathlib import Path


def drop_stale_cache(module_file: str, dependencies: tuple[str, ...]) -> None:
    """Invalidate `module_file`'s numba cache when any file in `dependencies` (same folder) changed."""
    here = Path(module_file).resolve()
    folder = here.parent
    digest = hashlib.sha256(b"".join((folder / f).read_bytes() for f in dependencies)).hexdigest()
    cache = folder / "__pycache__"
    stamp = cache / f"{here.stem}.deps"
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for index in cache.glob(f"{here.stem}.*.nbi"):
            index.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # a read-only install: numba cannot cache there either
        pass
