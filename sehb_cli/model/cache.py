"""Whether the compiled model is in numba's disk cache: so that a command can say it compiles.

numba keeps its cache beside the source (``__pycache__``), in ``NUMBA_CACHE_DIR`` when set, or in
the user's cache folder when the source folder cannot be written; an index file ``*.nbi`` names
each cached function. This looks for the model's right-hand side in those places without
compiling anything.
"""

from __future__ import annotations

import os
from pathlib import Path

MARKER = "core.brake_rhs-"
"""Name prefix of the index file of the brake's compiled right-hand side (made by the first step
response: :data:`sehb_cli.model.core.CALLBACKS`)."""


def _folders() -> list[Path]:
    here = Path(__file__).resolve().parent
    if os.environ.get("NUMBA_CACHE_DIR"):  # numba caches there alone when it can write there
        given = Path(os.environ["NUMBA_CACHE_DIR"])
        if os.access(given if given.exists() else given.parent, os.W_OK):
            return [given]
    folders = [here / "__pycache__"]
    try:
        from numba.misc.appdirs import user_cache_dir

        folders.append(Path(user_cache_dir(appname="numba")))
    except ImportError:  # pragma: no cover - numba moved its helper
        pass
    return folders


def _writable(folder: Path) -> bool:
    """Whether numba can cache in ``folder``: as numba tries it, by making the folder and a
    temporary file in it (the permission bits would not tell a read-only file system, nor root)."""
    import tempfile

    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def candidate_folders() -> list[Path]:
    """The folders numba tries for the model's cache, in its order: ``NUMBA_CACHE_DIR`` when set,
    the source's ``__pycache__``, the user's cache folder."""
    folders = [Path(os.environ["NUMBA_CACHE_DIR"])] if os.environ.get("NUMBA_CACHE_DIR") else []
    folders.append(Path(__file__).resolve().parent / "__pycache__")
    try:
        from numba.misc.appdirs import user_cache_dir

        folders.append(Path(user_cache_dir(appname="numba")))
    except ImportError:  # pragma: no cover - numba moved its helper
        pass
    return folders


def unwritable_cache(folders: list[Path] | None = None) -> list[Path]:
    """The folders tried when numba can write none of them (it then compiles the model anew in
    every process, silently); an empty list when the cache works."""
    folders = candidate_folders() if folders is None else folders
    return [] if any(_writable(f) for f in folders) else folders


def cache_notice(folders: list[Path] | None = None) -> str | None:
    """One line for stderr when numba's cache cannot be written: what it costs and the fix."""
    tried = unwritable_cache(folders)
    if not tried:
        return None
    return (
        f"note: numba cannot write its cache ({', '.join(str(f) for f in tried)}: none writable), so "
        "every run compiles the parts of the model it runs again (10 to 20 s); set NUMBA_CACHE_DIR to a "
        "folder you can write, e.g. export NUMBA_CACHE_DIR=$HOME/.cache/numba-sehb"
    )


def compiled_model_cached() -> bool:
    """True where an index of the compiled model exists in one of numba's cache folders."""
    for folder in _folders():
        if folder.is_dir() and any(folder.rglob(f"{MARKER}*.nbi")):
            return True
    return False
