"""A run's output folder, written whole or not at all.

``tivbi run --out FOLDER`` replaces FOLDER as a whole: :func:`staged_folder`
yields a fresh temporary sibling (``.FOLDER.tivbi-PID-XXXX.new``), the run
writes every file there, and at the end the new folder is swapped into place
(one atomic ``renameat2(RENAME_EXCHANGE)`` on Linux; elsewhere: old folder
renamed aside, new one renamed in) and the old one deleted. A kill therefore
leaves either the old complete folder or the new complete one (plus a hidden
sibling that the next run into FOLDER removes), never stale VTK frames of an
earlier run beside new ones, nor a ``.pvd`` that mixes two runs.

:func:`check_out_folder` is the check made before simulating: FOLDER must be
writable (or creatable), and, where it exists and is not empty, a tivbi run
folder (it holds ``summary.json``): tivbi will not replace a folder of other
files (the user's home directory, say).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import re
import shutil
import tempfile
from pathlib import Path

from tivbi import validate
from tivbi.errors import InputError

#: the file that marks a folder as a tivbi run folder
MARKER = "summary.json"
_STAGE = re.compile(r"^\.(?P<name>.+)\.tivbi-(?P<pid>\d+)-[^.]*\.(?P<kind>new|old)$")


def check_out_folder(out, field: str = "--out") -> Path:
    """``out`` as a Path, if a run may be written there (see the module doc); an
    InputError naming ``field``, the folder and what is accepted otherwise."""
    given = Path(out)
    validate.writable_folder(field, given)
    path = Path(os.path.abspath(given))
    if path.parent == path:
        raise InputError(
            f"{field} = {str(given)!r}: the root folder cannot be a run folder; give a new or "
            "empty folder, or an earlier tivbi run folder"
        )
    real, cwd = Path(os.path.realpath(given)), Path(os.path.realpath(os.getcwd()))
    if real == cwd or real in cwd.parents:
        raise InputError(
            f"{field} = {str(given)!r} is the current folder (or holds it); tivbi replaces the "
            "run folder as a whole: give a new or empty folder, or an earlier tivbi run folder"
        )
    if path.is_dir():
        if not os.access(path.parent, os.W_OK | os.X_OK):
            raise InputError(
                f"{field} = {str(given)!r}: its parent folder {str(path.parent)!r} is not "
                "writable (the run folder is written beside it and moved into place)"
            )
        if any(path.iterdir()) and not (path / MARKER).is_file():
            raise InputError(
                f"{field} = {str(given)!r} is a folder that is not empty and not a tivbi run "
                f"folder (it has no {MARKER}); tivbi replaces the run folder as a whole, so it "
                "will not write there: give a new or empty folder, or an earlier tivbi run folder"
            )
    return given


@contextlib.contextmanager
def staged_folder(out, field: str = "--out"):
    """Yield an empty temporary sibling of ``out``; when the block ends without an
    exception it replaces ``out`` as a whole (see the module doc). On an exception
    the temporary folder is deleted and ``out`` is left as it was."""
    check_out_folder(out, field)
    path = Path(os.path.abspath(out))
    if path.is_symlink():
        path = path.resolve()
    parent = path.parent
    parent.mkdir(parents=True, exist_ok=True)
    _recover(path)
    new = Path(tempfile.mkdtemp(prefix=f".{path.name}.tivbi-{os.getpid()}-", suffix=".new", dir=parent))
    try:
        yield new
    except BaseException:
        shutil.rmtree(new, ignore_errors=True)
        raise
    os.chmod(new, 0o777 & ~_umask())  # mkdtemp makes 0700; a run folder is an ordinary folder
    if not path.exists():
        os.rename(new, path)
        return
    if _exchange(new, path):  # now ``new`` holds the old folder
        shutil.rmtree(new, ignore_errors=True)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{path.name}.tivbi-{os.getpid()}-", suffix=".old", dir=parent))
    os.rename(path, old)  # onto the empty folder just made: replaces it
    os.rename(new, path)
    shutil.rmtree(old, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where the
    system or file system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = (ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint)
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.EPERM):
        return False
    raise OSError(code, os.strerror(code), str(b))


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _recover(path: Path) -> None:
    """Tidy what a killed run into ``path`` left beside it: restore an old folder moved
    aside just before the kill (when ``path`` is missing), delete unfinished ones.
    Folders of a run still in progress (its process alive) are left alone."""
    stale = {"new": [], "old": []}
    for sibling in path.parent.iterdir():
        m = _STAGE.match(sibling.name)
        if m and m["name"] == path.name and sibling.is_dir() and not _alive(int(m["pid"])):
            stale[m["kind"]].append(sibling)
    for old in stale["old"]:
        if not path.exists() and (old / MARKER).is_file():
            os.rename(old, path)
        else:
            shutil.rmtree(old, ignore_errors=True)
    for new in stale["new"]:
        shutil.rmtree(new, ignore_errors=True)
