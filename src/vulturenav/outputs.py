"""Output files that are whole or absent: a write goes to a temporary file beside the target, renamed over it.

A failed write (a full disk, an exception while drawing, Ctrl-C) removes the temporary file and leaves
whatever was at the target before, so no command leaves a broken figure, page, JSON or scenario file
behind as if it were its result. A target that exists but is not a regular file (a terminal, a
named pipe) is written in place: renaming over a device would replace the device node itself. So is a
path under /dev or /proc (``/dev/stdout`` redirected to a file, ``/dev/fd/3``): the rename would land on
the file the shell opened, replacing what ``>>`` appends to and orphaning the program's other output. A
file the user may write in a folder they may not is written in place too, as ``open(path, "w")`` would, and
one that cannot be renamed over (a file bind-mounted into a container: EBUSY) is filled from the temporary
file. A symbolic link is followed, so the file it points to is replaced and the link kept; a file the user
may not write is refused as ``open(path, "w")`` would refuse it. A replaced file keeps its permission bits
(not its owner, nor its hard links: a rename makes a new file).
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
from pathlib import Path
from typing import Iterator


def _umask() -> int:
    """The process's file-creation mask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _through_a_descriptor(path: Path) -> bool:
    """Whether ``path`` or a symbolic link on the way to its file lies under /dev or /proc (an open file's alias)."""
    p = Path(os.path.abspath(path))
    for _ in range(40):  # the kernel's own limit on a chain of links
        if p.parts[1:2] in (("dev",), ("proc",)):
            return True
        if not p.is_symlink():
            return False
        p = Path(os.path.abspath(p.parent / os.readlink(p)))
    return False


def in_place(path: str | os.PathLike) -> bool:
    """Whether ``path`` is written in place, not replaced: an existing device or pipe, or a path via /dev or /proc."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return False
    return not stat.S_ISREG(mode) or _through_a_descriptor(Path(path))


def _short(name: str, limit: int) -> str:
    """``name`` cut to at most ``limit`` bytes in the file system's encoding (whole characters)."""
    while len(os.fsencode(name)) > limit:
        name = name[:-1]
    return name


@contextlib.contextmanager
def replacing(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, so writers pick the format by it) that replaces
    ``path`` when the block succeeds and is removed when it raises."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode  # follows a symbolic link
    except (FileNotFoundError, NotADirectoryError):
        mode = None
    if mode is not None and in_place(path):
        yield path  # a device, a pipe or an open file's alias: written in place
        return
    target = path.resolve() if path.is_symlink() else path
    if mode is not None and not os.access(target, os.W_OK):  # a read-only file stays protected, as with open(path, "w")
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
    suffix = target.suffix if len(os.fsencode(target.suffix)) <= 32 else ""  # a name's limit is 255 bytes
    try:
        fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{_short(target.name, 100)}.", suffix=suffix)
    except PermissionError:
        if mode is None:
            raise  # a new file in a folder the user may not write
        yield path  # a writable file in a read-only folder: no temporary file can sit beside it
        return
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        os.chmod(tmp, stat.S_IMODE(mode) if mode is not None else 0o666 & ~_umask())
        yield tmp
        try:
            os.replace(tmp, target)
        except OSError as exc:
            if exc.errno not in (errno.EBUSY, errno.EXDEV) or mode is None:
                raise
            shutil.copyfile(tmp, target)  # a file bind-mounted into a container cannot be renamed over: filled in place
            tmp.unlink()
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` whole or not at all; return the path."""
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
