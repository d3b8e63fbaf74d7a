"""Output targets: one file written atomically (or through, or to stdout), or a folder replaced
as one complete set.

One file (``open_output``): ``-`` is stdout; a target that exists and is not a regular file
(a FIFO, a device such as /dev/null) is written through, never replaced; otherwise the text
goes to a temporary file beside the target's real path (symlinks resolved, so a link keeps
pointing at the updated file), takes the old file's mode, and is renamed over it.

A folder (``output_folder``): the whole set is built in a temporary folder beside the target,
then swapped in with one ``renameat2(RENAME_EXCHANGE)`` (Linux 3.15 and later, on ext4, xfs,
btrfs, tmpfs and most local file systems), so the folder holds the complete old set up to that
call and the complete new set after it, whatever interrupts the run (SIGINT, SIGTERM, kill -9).
SIGINT and SIGTERM are held back for the few system calls of the swap. Where the exchange is not
available the fallback is two renames: for the instant between them the folder is absent and
its old set sits beside it as ``.NAME.<pid>.old``. Every later write into the same folder first
recovers from an interrupted run: it renames such an ``.old`` folder back when the folder is
missing, and removes the temporaries of runs that are no longer alive. Files in the folder that
the command does not write (a note of the user's) are carried over into the new set by hard
link; a subfolder the command did not write makes it refuse the folder.
"""

from __future__ import annotations

import ctypes
import fnmatch
import os
import shutil
import signal
import stat
import sys
from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import InputError, OutputError

STDOUT = "-"


def _is_stdout(path) -> bool:
    return str(path) == STDOUT


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _check_not_input(real: Path, shown: str, inputs: Iterable) -> None:
    for given in inputs:
        if given is not None and _same_file(real, Path(given)):
            raise InputError(f"{shown} is the input file {given}: writing it would destroy the input; give another "
                             "output", field="option -o")


def file_target(path, inputs: Iterable = ()) -> Path | None:
    """Check a single-file output before any work: None for stdout, else the target's real
    path. A folder, or an input file, is refused (InputError, exit 2)."""
    if _is_stdout(path):
        return None
    real = Path(os.path.realpath(path))
    if real.is_dir():
        raise InputError(f"{path} is a folder; give a file name (for example {Path(path) / 'out.csv'})",
                         field="option -o")
    _check_not_input(real, str(path), inputs)
    return real


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _temp_name(name: str, kind: str) -> str:
    """``.NAME.<pid>-<random>.<kind>``: the pid tells a later run whether its writer is alive."""
    return f".{name}.{os.getpid()}-{os.urandom(4).hex()}.{kind}"  # (secrets.token_hex, without its import)


def _leftovers(parent: Path, name: str, kind: str):
    """Temporaries ``.NAME.<pid>-*.<kind>`` beside ``name`` whose writer is no longer running."""
    prefix, suffix = f".{name}.", f".{kind}"
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for entry in entries:
        middle = entry.name[len(prefix):-len(suffix)] if entry.name.startswith(prefix) and \
            entry.name.endswith(suffix) else ""
        pid = middle.partition("-")[0]
        if pid.isdigit() and not _pid_alive(int(pid)):
            yield Path(entry.path)


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        try:
            path.unlink()
        except OSError:
            pass


def _cannot(path, e: OSError) -> OutputError:
    return OutputError(f"cannot write here ({e.strerror or e})", source=str(path))


@contextmanager
def open_output(path, binary: bool = False, inputs: Iterable = ()):
    """Open ``path`` for writing a result; ``-`` is stdout. See the module docstring.

    On success the file is complete; after an error or an interrupt a regular target keeps its
    old content (or does not exist) and no temporary is left.
    """
    kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
    if _is_stdout(path):
        stream = sys.stdout.buffer if binary else sys.stdout
        if binary and sys.stdout.isatty():
            raise InputError("-o - would write binary image data to the terminal; redirect it (> file.png) "
                             "or give a file", field="option -o")
        yield stream
        stream.flush()
        return
    real = file_target(path, inputs)
    assert real is not None  # stdout was handled above
    try:
        real.parent.mkdir(parents=True, exist_ok=True)
        old = os.stat(real) if real.exists() else None
    except OSError as e:
        raise _cannot(path, e) from e
    if old is not None and not stat.S_ISREG(old.st_mode):
        try:  # a FIFO, a device, a socket: write through, never replace it
            with open(real, "wb" if binary else "w", **kwargs) as f:
                yield f
        except OSError as e:
            raise _cannot(path, e) from e
        return
    for stale in _leftovers(real.parent, real.name, "part"):
        _remove(stale)
    tmp = real.parent / _temp_name(real.name, "part")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as e:
        raise _cannot(path, e) from e
    try:
        if old is not None:
            os.chmod(tmp, stat.S_IMODE(old.st_mode))
            if (old.st_uid, old.st_gid) != (os.getuid(), os.getgid()):
                try:
                    os.chown(tmp, old.st_uid, old.st_gid)
                except PermissionError:
                    pass
        else:
            os.chmod(tmp, 0o666 & ~_umask())  # a new result file is as readable as any other
        with os.fdopen(fd, "wb" if binary else "w", **kwargs) as f:
            yield f
        os.replace(tmp, real)
    except BaseException as e:
        _remove(tmp)
        if isinstance(e, OSError):
            raise _cannot(path, e) from e
        raise


def write_text(path, text: str, inputs: Iterable = ()) -> None:
    """Write ``text`` to ``path`` (see ``open_output``), or to stdout when ``path`` is ``-``."""
    with open_output(path, inputs=inputs) as f:
        f.write(text)


# -- folders ---------------------------------------------------------------------------------

_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False when this system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    errno = ctypes.get_errno()
    if errno in (38, 22, 95):  # ENOSYS, EINVAL, EOPNOTSUPP: not on this kernel or file system
        return False
    raise OSError(errno, os.strerror(errno), str(b))


@contextmanager
def _signals_held():
    """Hold SIGINT and SIGTERM back (delivered on leaving) while a swap must not be cut."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def recover(folder: Path) -> None:
    """Undo what an interrupted run left beside ``folder``: put back its old set if the folder
    is missing (the two-rename fallback cut between its renames), remove dead runs' temporaries."""
    parent, name = folder.parent, folder.name
    for old in _leftovers(parent, name, "old"):
        if not os.path.lexists(folder):
            os.rename(old, folder)
        else:
            _remove(old)
    for stale in _leftovers(parent, name, "part"):
        _remove(stale)


def _owned(name: str, owned: Iterable[str]) -> bool:
    return any(fnmatch.fnmatchcase(name, pattern) for pattern in owned)


def folder_target(path, owned: Iterable[str], inputs: Iterable = ()) -> Path:
    """Check a folder output before any work; returns its real path. Refuses ``-``, a file, the
    current folder (or one holding it), a folder holding a subfolder the command does not write,
    and a folder whose set would replace an input file (InputError, exit 2)."""
    owned = tuple(owned)
    if _is_stdout(path):
        raise InputError("this command writes a folder of files, not one stream: '-' (stdout) cannot be its "
                         "output; give a folder", field="option -o")
    real = Path(os.path.realpath(path))
    if real.exists() and not real.is_dir():
        raise InputError(f"{path} is a file; this command writes a folder (give a folder name)", field="option -o")
    cwd = Path(os.path.realpath(os.getcwd()))
    if real == cwd or real in cwd.parents:
        raise InputError(f"{path} is the current folder or holds it: the output folder is replaced as a whole, "
                         "so give a subfolder (for example -o results)", field="option -o")
    if real.is_dir():
        for entry in os.scandir(real):
            if not _owned(entry.name, owned) and entry.is_dir(follow_symlinks=False):
                raise InputError(f"{path} holds the folder {entry.name}, which cablebot did not write: the output "
                                 "folder is replaced as a whole, so give another one", field="option -o")
    for given in inputs:
        if given is None:
            continue
        inside = Path(os.path.realpath(given))
        if inside.parent == real and _owned(inside.name, owned):
            raise InputError(f"the input {given} is one of the files this command writes into {path}: give "
                             "another output folder", field="option -o")
    return real


class FolderWriter:
    """The set being built: ``open(name)`` a file of it (a context manager, like open_output)."""

    def __init__(self, root: Path, shown: Path) -> None:
        self.root, self.shown = root, shown
        self.names: list[str] = []

    @contextmanager
    def open(self, name: str, binary: bool = False):
        self.names.append(name)
        kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
        try:
            with open(self.root / name, "wb" if binary else "w", **kwargs) as f:
                yield f
        except OSError as e:
            raise _cannot(self.shown / name, e) from e

    def write_text(self, name: str, text: str) -> None:
        with self.open(name) as f:
            f.write(text)

    def shown_paths(self) -> list[str]:
        return [str(self.shown / n) for n in self.names]


def _carry_over(old: Path, new: Path, owned: tuple[str, ...]) -> None:
    """The user's own files of the old folder, hard-linked (else copied) into the new set."""
    for entry in os.scandir(old):
        if _owned(entry.name, owned) or os.path.lexists(new / entry.name):
            continue
        if entry.is_symlink():
            os.symlink(os.readlink(entry.path), new / entry.name)
        elif entry.is_file(follow_symlinks=False):
            try:
                os.link(entry.path, new / entry.name)
            except OSError:
                shutil.copy2(entry.path, new / entry.name)


def _swap_in(tmp: Path, target: Path) -> None:
    """Make ``tmp`` the folder ``target``; the old set, if any, ends at ``tmp`` (then removed)."""
    if not os.path.lexists(target):
        try:
            os.rename(tmp, target)
            return
        except OSError:
            if not os.path.lexists(target):
                raise
    if _exchange(tmp, target):
        return
    aside = target.parent / _temp_name(target.name, "old")
    os.rename(target, aside)
    os.rename(tmp, target)
    os.rename(aside, tmp)


@contextmanager
def output_folder(path, owned: Iterable[str] = ("*",), inputs: Iterable = ()):
    """Build a folder's files as one set and swap it in on success (see the module docstring).

    ``owned``: name patterns of the files this command writes; an old folder's files that
    match them belong to the old set and go with it, others are kept. Yields a FolderWriter.
    """
    owned = tuple(owned)
    target = folder_target(path, owned, inputs)
    shown = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        recover(target)
        tmp = target.parent / _temp_name(target.name, "part")
        os.mkdir(tmp)
    except OSError as e:
        raise _cannot(shown, e) from e
    try:
        yield FolderWriter(tmp, shown)
        with _signals_held():
            if target.is_dir():
                _carry_over(target, tmp, owned)
            _swap_in(tmp, target)
            _remove(tmp)
    except BaseException as e:
        with _signals_held():
            _remove(tmp)
        if isinstance(e, OSError):
            raise _cannot(shown, e) from e
        raise
