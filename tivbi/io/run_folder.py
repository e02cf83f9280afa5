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
files (the user's home directory, say), nor, unless forced, the run of another
case (its ``summary.json`` holds the inputs; settings of the written output
only, :data:`OUTPUT_ONLY`, do not make another case).

:func:`run_name` names the default folder ``runs/NAME``: the case's name, then
the settings in which it differs from the case it was made from (the case file
or preset): ``paper`` for the preset as shipped, ``paper-speed80-grade-B`` with
two flags, and a short hash of the differences after the readable part where
that part does not say everything (a table or list, one vehicle's field, a
file path, or more than :data:`MAX_SUFFIX` characters).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import json
import os
import re
import shutil
import tempfile
from pathlib import Path

from tivbi import validate
from tivbi.case import differences
from tivbi.errors import InputError

#: the file that marks a folder as a tivbi run folder
MARKER = "summary.json"
#: case settings that change only what is written (the ParaView frames), not the case
OUTPUT_ONLY = ("output.snapshot_every",)
#: longest readable suffix of a default run folder name (characters)
MAX_SUFFIX = 40
_UNIT = re.compile(r"_(kmh|m|s|hz|n_m2|kg_per_m|pa)$")
_STAGE = re.compile(r"^\.(?P<name>.+)\.tivbi-(?P<pid>\d+)-[^.]*\.(?P<kind>new|old)$")


def run_name(case, base) -> str:
    """The default run folder name of ``case``, made from ``base`` (see the module doc)."""
    diff = case.differences(base, ignore=("name", *OUTPUT_ONLY))
    labels = [_label(key, here) for key, (here, _) in diff.items()]
    suffix = re.sub(r"[^A-Za-z0-9._+-]", "_", "-".join(text for text, _ in labels))
    if not all(complete for _, complete in labels) or len(suffix) > MAX_SUFFIX:
        text = json.dumps({k: here for k, (here, _) in diff.items()}, sort_keys=True)
        suffix = f"{suffix[:MAX_SUFFIX].rstrip('-')}-{hashlib.sha1(text.encode()).hexdigest()[:6]}"
    return f"{case.name}-{suffix}" if suffix else case.name


def _label(key: str, value) -> tuple[str, bool]:
    """A setting in a folder name (``speed80``, ``grade-B``, ``no-static_correction``)
    and whether that says it all (not for one vehicle's field, a table or list, a path)."""
    parts = key.split(".")
    name = _UNIT.sub("", parts[-1])
    complete = len(parts) == 2
    if isinstance(value, (list, dict)):
        return name, False
    if isinstance(value, bool):
        return (name if value else f"no-{name}"), complete
    if isinstance(value, (int, float)):
        return f"{name}{value:g}", complete
    if value is None:
        return f"{name}-auto", complete
    if "/" in value or "\\" in value or "." in value:
        return f"{name}-{Path(value).stem}", False
    return f"{name}-{value}", complete


def check_out_folder(out, field: str = "--out", inputs: dict | None = None, force: bool = False) -> Path:
    """``out`` as a Path, if a run may be written there (see the module doc); an
    InputError naming ``field``, the folder and what is accepted otherwise. With
    ``inputs`` (:meth:`Case.to_dict`), an earlier run folder of another case is
    refused unless ``force``."""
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
        if inputs is not None and not force and (path / MARKER).is_file():
            _check_same_case(path / MARKER, inputs, field, given)
    return given


def _check_same_case(marker: Path, inputs: dict, field: str, given: Path) -> None:
    """InputError unless the run folder of ``marker`` holds a run of the case ``inputs``."""
    again = f"give another {field}, or add --force to replace it"
    try:
        stored = json.loads(marker.read_text()).get("inputs")
        diff = differences(stored, inputs, ignore=OUTPUT_ONLY)
    except (OSError, ValueError, AttributeError, TypeError, KeyError) as exc:
        raise InputError(
            f"{field} = {str(given)!r} holds a run folder whose {MARKER} does not say which case it is "
            f"({type(exc).__name__}); {again}"
        ) from None
    if diff:
        shown = "; ".join(
            f"{k}: {_short(there)} there, {_short(here)} now" for k, (there, here) in list(diff.items())[:3]
        )
        more = f" and {len(diff) - 3} more" if len(diff) > 3 else ""
        raise InputError(f"{field} = {str(given)!r} holds the run of another case ({shown}{more}); {again}")


def _short(value, width: int = 48) -> str:
    """``repr(value)``, cut to ``width`` characters (a list of stress points is long)."""
    text = repr(value)
    return text if len(text) <= width else text[: width - 3] + "..."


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
