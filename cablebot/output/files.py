"""Output targets: one file written atomically (or through, or to stdout).

One file (``open_output``): ``-`` is stdout; a write-protected file (one this process may
not write, as ``echo > file`` would say) is refused unless ``replace_protected`` is set (the
CLI's ``--force``); a target that exists and is not a regular file
(a FIFO, a device such as /dev/null) is written through, never replaced; otherwise the text
goes to a temporary file beside the target's real path (symlinks resolved, so a link keeps
pointing at the updated file), takes the old file's mode, and is renamed over it.

A folder of files as one set: ``folders.py``.
"""

from __future__ import annotations

import contextvars
import errno
import hashlib
import os
import shutil
import stat
import sys
from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..errors import InputError, OutputError

STDOUT = "-"

#: Replace write-protected outputs too (the CLI's --force): a file or folder this process may not
#: write is otherwise refused, as the shell's ``>`` would refuse it, though renaming over it works.
replace_protected: contextvars.ContextVar[bool] = contextvars.ContextVar("replace_protected", default=False)


def check_writable(real: Path, path, field: str) -> None:
    """Refuse to replace an existing output this process may not write, unless ``replace_protected``.

    An output is replaced by renaming a new file over it, which needs only the folder's write
    permission: without this check a file made read-only (0444) to keep it would be replaced.

    Parameters
    ----------
    real : pathlib.Path
        The output's real path.
    path : str or pathlib.Path
        The output as given, for the message.
    field : str
        The option that gave it.

    Raises
    ------
    InputError
        ``real`` exists and its permissions deny writing to this process.
    """
    if replace_protected.get() or not os.path.lexists(real):
        return
    if not os.access(real, os.W_OK, effective_ids=os.access in os.supports_effective_ids):
        raise InputError(
            f"{_shown(path)} is write-protected ({os.strerror(errno.EACCES)}); give --force to replace it",
            field=field,
        )


def is_stdout(path) -> bool:
    """Whether ``path`` is ``-`` or a name of the descriptor stdout is (/dev/stdout, /dev/fd/1,
    /proc/self/fd/1): a temporary renamed over that name would replace the file stdout was
    redirected to.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    bool
    """
    text = str(path)
    if text == STDOUT:
        return True
    if not text.startswith(("/dev/", "/proc/")):
        return False
    return os.path.normpath(text) in ("/dev/stdout", "/dev/fd/1", "/proc/self/fd/1", f"/proc/{os.getpid()}/fd/1")


def stdout_option(value: str | None) -> str | None:
    """An -o value with stdout's other names made ``-`` (what -o's callback makes of it).

    Parameters
    ----------
    value : str or None

    Returns
    -------
    str or None
    """
    return STDOUT if value is not None and is_stdout(value) else value


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _check_not_input(real: Path, shown: str, inputs: Iterable, field: str) -> None:
    for given in inputs:
        if given is not None and _same_file(real, Path(given)):
            raise InputError(
                f"{shown} is the input file {given}: writing it would destroy the input; give another output",
                field=field,
            )


def _shown(path, limit: int = 80) -> str:
    """A path for a message, its middle cut when long (a name can be thousands of characters)."""
    text = str(path)
    return text if len(text) <= limit else f"{text[: limit // 2]}...{text[-limit // 2 :]} ({len(text):,} characters)"


def path_mode(real: Path, path, field: str, kind: str) -> int:
    """``real``'s st_mode, 0 when it does not exist yet.

    An output path that cannot be one (a file where its path needs a folder, a name longer than
    the file system takes, a loop of links) is an InputError naming ``path`` as given.

    Parameters
    ----------
    real : Path
        The path resolved.
    path : str or Path
        As given.
    field : str
        The parameter or option that gave it.
    kind : str
        What is written ("a file", "a folder").

    Returns
    -------
    int

    Raises
    ------
    InputError
        The path cannot be one.
    """
    try:
        return os.stat(real).st_mode
    except FileNotFoundError:
        return 0
    except NotADirectoryError:
        raise InputError(
            f"{_shown(path)}: cannot be {kind} here (a folder on its path is a file)", field=field
        ) from None
    except OSError as e:
        raise InputError(f"{_shown(path)}: cannot be {kind} here ({e.strerror or e})", field=field) from None


def name_fits(name: str, field: str, folder=".") -> None:
    """Check that ``name`` (one name, no folder part) can be a file's in ``folder``, before any work.

    Parameters
    ----------
    name : str
    field : str
        The option that gave it (``option --figure``).
    folder : str or pathlib.Path, optional
        Where it goes (its file system's limit; the current folder's when it does not exist yet).

    Raises
    ------
    InputError
        The name is longer than the file system takes.
    """
    try:
        limit = os.pathconf(folder if os.path.isdir(folder) else ".", "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    if len(os.fsencode(name)) > limit:
        raise InputError(f"{_shown(name)}: cannot be a file here ({os.strerror(errno.ENAMETOOLONG)})", field=field)


def file_target(path, inputs: Iterable = (), field: str = "option -o") -> Path | None:
    """Check a single-file output before any work.

    Parameters
    ----------
    path : str or pathlib.Path
        The output, ``-`` for stdout.
    inputs : iterable of paths, optional
        The command's input files, which the output must not be.
    field : str, optional
        The option that gave it, for the error (``option --figure``).

    Returns
    -------
    pathlib.Path or None
        The target's real path, None for stdout.

    Raises
    ------
    InputError
        ``path`` is a folder (or ends in a slash, as a folder's name) or one of the inputs, or its
        name cannot be a file's (too long), or it is write-protected (``check_writable``).
    """
    if is_stdout(path):
        return None
    real = Path(os.path.realpath(path))
    if stat.S_ISDIR(path_mode(real, path, field, "a file")) or str(path).endswith(os.sep):  # `-o results/`: a folder
        folder = "a folder" if real.is_dir() else "a folder (it ends in /)"
        raise InputError(f"{path} is {folder}; give a file name (for example {Path(path) / 'out.csv'})", field=field)
    _check_not_input(real, str(path), inputs, field)
    check_writable(real, path, field)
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


def _temp_prefix(name: str) -> str:
    """``.cablebot-<hash of NAME>-``: short, so that a NAME the file system takes (up to 255
    bytes) has a temporary it takes too, and still NAME's own (a later run finds its leftovers)."""
    return f".cablebot-{hashlib.sha256(os.fsencode(name)).hexdigest()[:12]}-"


def temp_name(name: str, kind: str, pid: int | None = None) -> str:
    """``.cablebot-<hash>-<pid>-<random>.<kind>``: the pid tells a later run whether its writer is alive.

    Parameters
    ----------
    name : str
        The file the temporary becomes.
    kind : str
        Its suffix.
    pid : int, optional
        The writer's (default this process).

    Returns
    -------
    str
    """
    return f"{_temp_prefix(name)}{pid or os.getpid()}-{os.urandom(4).hex()}.{kind}"  # (secrets.token_hex)


def leftovers(parent: Path, name: str, kind: str):
    """Temporaries ``.cablebot-<hash>-<pid>-*.<kind>`` beside ``name`` whose writer is no longer running.

    Parameters
    ----------
    parent : Path
    name : str
    kind : str

    Yields
    ------
    Path
    """
    prefix, suffix = _temp_prefix(name), f".{kind}"
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return
    for entry in entries:
        middle = (
            entry.name[len(prefix) : -len(suffix)]
            if entry.name.startswith(prefix) and entry.name.endswith(suffix)
            else ""
        )
        pid = middle.partition("-")[0]
        if pid.isdigit() and not _pid_alive(int(pid)):
            yield Path(entry.path)


def remove_path(path: Path) -> None:
    """Remove a file, link or folder, quietly (cleaning up after a failed write).

    Parameters
    ----------
    path : Path
    """
    if path.is_dir() and not path.is_symlink():
        try:  # a write-protected old set, replaced with --force: its files can go too
            os.chmod(path, stat.S_IRWXU)
        except OSError:
            pass
        shutil.rmtree(path, ignore_errors=True)
    else:
        try:
            path.unlink()
        except OSError:
            pass


def cannot_write(path, e: OSError) -> OutputError:
    """The OutputError of an OSError while writing ``path``.

    Parameters
    ----------
    path : str or Path
    e : OSError

    Returns
    -------
    OutputError
    """
    return OutputError(f"cannot write here ({e.strerror or e})", source=str(path))


@contextmanager
def open_output(path, binary: bool = False, inputs: Iterable = (), field: str = "option -o"):
    """Open ``path`` for writing a result; ``-`` is stdout (see the module docstring).

    On success the file is complete; after an error or an interrupt a regular target keeps its
    old content (or does not exist) and no temporary is left.

    Parameters
    ----------
    path : str or pathlib.Path
    binary : bool, optional
    inputs : iterable of paths, optional
        The command's input files, which the output must not be.
    field : str, optional
        The option that gave it, for the errors.

    Yields
    ------
    file object

    Raises
    ------
    InputError
        As ``file_target``, or binary data to a terminal.
    OutputError
        The file cannot be written.
    """
    kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
    if is_stdout(path):
        stream = sys.stdout.buffer if binary else sys.stdout
        if binary and sys.stdout.isatty():
            raise InputError(
                "- would write binary image data to the terminal; redirect it (> file.png) or give a file", field=field
            )
        yield stream
        stream.flush()
        return
    real = file_target(path, inputs, field)
    assert real is not None  # stdout was handled above
    try:
        real.parent.mkdir(parents=True, exist_ok=True)
        old = os.stat(real) if real.exists() else None
    except OSError as e:
        raise cannot_write(path, e) from e
    if old is not None and not stat.S_ISREG(old.st_mode):
        try:  # a FIFO, a device, a socket: write through, never replace it
            with open(real, "wb" if binary else "w", **kwargs) as f:
                yield f
        except OSError as e:
            raise cannot_write(path, e) from e
        return
    for stale in leftovers(real.parent, real.name, "part"):
        remove_path(stale)
    tmp = real.parent / temp_name(real.name, "part")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as e:
        raise cannot_write(path, e) from e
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
        remove_path(tmp)
        if isinstance(e, OSError):
            raise cannot_write(path, e) from e
        raise


def write_text(path, text: str, inputs: Iterable = ()) -> None:
    """Write ``text`` to ``path`` (see ``open_output``), or to stdout when ``path`` is ``-``.

    Parameters
    ----------
    path : str or pathlib.Path
    text : str
    inputs : iterable of paths, optional
        The command's input files, which the output must not be.

    Raises
    ------
    InputError, OutputError
        As ``open_output``.
    """
    with open_output(path, inputs=inputs) as f:
        f.write(text)
