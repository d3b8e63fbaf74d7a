"""Output folders: a folder replaced as one complete set.

A folder (``output_folder``): the whole set is built in a temporary folder beside the target,
then swapped in with two renames (the old set aside, the new one in; portable, on any file
system that renames folders), so the folder holds the complete old set or the complete new set,
whatever interrupts the run (SIGINT, SIGTERM, kill -9), except for the instant between the two
renames, when it is absent and its old set sits beside it as
``.cablebot-<hash>-<pid>-<random>.old``. SIGINT and SIGTERM are held back for the few system
calls of the swap. Every later write into the same folder first recovers from an interrupted
run: it renames such an ``.old`` folder back when the folder is missing, and removes the
temporaries of runs that are no longer alive. Files in the folder that
this run does not write (a note of the user's, a ``sweep.md``) are carried over into the new set
by hard link; any subfolder makes it refuse the folder. The set's ``run.json`` lists the files
the run wrote (``files``), so that the next run drops them too when it does not write them again
(a figure of a custom name), unless they were changed after that run; a folder without one loses
only the files of the names this run writes.
"""

from __future__ import annotations

import fnmatch
import os
import shutil
import stat
from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .. import stops
from ..errors import InputError
from .files import cannot_write, check_writable, is_stdout, leftovers, path_mode, remove_path, temp_name


def recover(folder: Path) -> None:
    """Undo what an interrupted run left beside ``folder``.

    Puts back its old set if the folder is missing (the two-rename fallback cut between its
    renames) and removes dead runs' temporaries.

    Parameters
    ----------
    folder : pathlib.Path
        The output folder's real path.
    """
    parent, name = folder.parent, folder.name
    for old in leftovers(parent, name, "old"):
        if not os.path.lexists(folder):
            os.rename(old, folder)
        else:
            remove_path(old)
    for stale in leftovers(parent, name, "part"):
        remove_path(stale)


def _owned(name: str, owned: Iterable[str]) -> bool:
    return any(fnmatch.fnmatchcase(name, pattern) for pattern in owned)


def folder_target(path, owned: Iterable[str], inputs: Iterable = ()) -> Path:
    """Check a folder output before any work.

    Parameters
    ----------
    path : str or pathlib.Path
    owned : iterable of str
        Name patterns of the files the command writes.
    inputs : iterable of paths, optional
        The command's input files.

    Returns
    -------
    pathlib.Path
        The folder's real path.

    Raises
    ------
    InputError
        ``-``, a file, the current folder (or one holding it), a folder holding a subfolder (the
        commands write none, so it is the user's, whatever its name), or one whose set would replace an input file.
    """
    owned = tuple(owned)
    if is_stdout(path):
        raise InputError(
            "this command writes a folder of files, not one stream: '-' (stdout) cannot be its output; give a folder",
            field="option -o",
        )
    real = Path(os.path.realpath(path))
    mode = path_mode(real, path, "option -o", "a folder")  # 0: a new folder
    if mode and not stat.S_ISDIR(mode):
        raise InputError(f"{path} is a file; this command writes a folder (give a folder name)", field="option -o")
    check_writable(real, path, "option -o")
    cwd = Path(os.path.realpath(os.getcwd()))
    if real == cwd or real in cwd.parents:
        raise InputError(
            f"{path} is the current folder or holds it: the output folder is replaced as a whole, "
            "so give a subfolder (for example -o results)",
            field="option -o",
        )
    if real.is_dir():
        for entry in os.scandir(real):
            if entry.is_dir(follow_symlinks=False):  # never the command's, whatever its name (sweep.data/)
                raise InputError(
                    f"{path} holds the folder {entry.name}, which cablebot did not write: the output "
                    "folder is replaced as a whole, so give another one",
                    field="option -o",
                )
    for given in inputs:
        if given is None:
            continue
        inside = Path(os.path.realpath(given))
        if inside.parent == real and _owned(inside.name, owned):
            raise InputError(
                f"the input {given} is one of the files this command writes into {path}: give another output folder",
                field="option -o",
            )
    return real


class FolderWriter:
    """The set being built: ``open(name)`` a file of it (a context manager, like open_output)."""

    def __init__(self, root: Path, shown: Path) -> None:
        self.root, self.shown = root, shown
        self.names: list[str] = []

    @contextmanager
    def open(self, name: str, binary: bool = False):
        """Open a file of the set being built (a context manager, like ``open_output``).

        Parameters
        ----------
        name : str
            The file's name in the folder.
        binary : bool, optional

        Yields
        ------
        file object

        Raises
        ------
        OutputError
            The file cannot be written.
        """
        self.names.append(name)
        kwargs: dict[str, Any] = {} if binary else {"encoding": "utf-8", "newline": ""}
        try:
            with open(self.root / name, "wb" if binary else "w", **kwargs) as f:
                yield f
        except OSError as e:
            raise cannot_write(self.shown / name, e) from e

    def write_text(self, name: str, text: str) -> None:
        """Write a text file of the set.

        Parameters
        ----------
        name : str
        text : str

        Raises
        ------
        OutputError
            The file cannot be written.
        """
        with self.open(name) as f:
            f.write(text)

    def shown_paths(self) -> list[str]:
        """The files written so far, as the user named the folder.

        Returns
        -------
        list of str
        """
        return [str(self.shown / n) for n in self.names]


#: The record of a run, in every set that has one (cli/common.run_json writes the rest of it).
RUN_RECORD = "run.json"


def _record_files(folder: Path, names: list[str]) -> None:
    """Add ``files`` (every file of the set) to the set's run.json, if it has one."""
    record = folder / RUN_RECORD
    if RUN_RECORD not in names:
        return
    import json  # (here, as every json use: a solve writes no JSON)

    from .documents import json_text

    document = json.loads(record.read_text(encoding="utf-8"))
    document["files"] = list(dict.fromkeys(names))
    record.write_text(json_text(document), encoding="utf-8")


def _previous_run(old: Path) -> tuple[set[str], int]:
    """The files the previous run wrote (its run.json's ``files``) and when it finished (ns)."""
    import json

    record = old / RUN_RECORD
    try:
        if record.is_symlink() or record.stat().st_size > 2**20:
            return set(), 0
        files = json.loads(record.read_text(encoding="utf-8")).get("files", [])
        return {f for f in files if isinstance(f, str)}, record.stat().st_mtime_ns
    except (OSError, ValueError, AttributeError):  # no record, or not one cablebot wrote
        return set(), 0


def _carry_over(old: Path, new: Path) -> None:
    """The user's own files of the old folder, hard-linked (else copied) into the new set: all
    but the files this run wrote and those the previous run wrote (its run.json's ``files``) and
    nobody changed since. A name pattern of the command's (``sweep.*``) claims none of them: a
    ``sweep.md`` of the user's stays."""
    previous, finished = _previous_run(old)
    for entry in os.scandir(old):
        if os.path.lexists(new / entry.name):
            continue
        if entry.name in previous and entry.stat(follow_symlinks=False).st_mtime_ns <= finished:
            continue  # the previous run's own file (a figure of another name): it goes with its set
        if entry.is_symlink():
            os.symlink(os.readlink(entry.path), new / entry.name)
        elif entry.is_file(follow_symlinks=False):
            try:
                os.link(entry.path, new / entry.name)
            except OSError:
                shutil.copy2(entry.path, new / entry.name)


def _chown(path: Path, uid: int, gid: int) -> None:
    """Give ``path`` an owner and group where permitted (root: any; a user: a group of theirs)."""
    try:
        os.chown(path, uid, gid)
    except OSError:  # not root: another owner is refused (EPERM), or the file system has none
        try:
            os.chown(path, -1, gid)
        except OSError:  # not a group of this user's: the default group stays
            pass


def _like_old(target: Path, tmp: Path) -> os.stat_result | None:
    """Give the new set the old folder's owner and group (where permitted: run as root, for
    ``sudo cablebot sweep -o ~/results``) and mode, setgid included, before any file is made in
    it (so files take the group as they would in the old folder); this process can write it
    while it is built. Returns the old folder's stat, None for a new folder."""
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return None
    if not stat.S_ISDIR(st.st_mode):
        return None
    now = os.stat(tmp)
    if (now.st_uid, now.st_gid) != (st.st_uid, st.st_gid):
        _chown(tmp, st.st_uid if now.st_uid != st.st_uid else -1, st.st_gid)
    os.chmod(tmp, stat.S_IMODE(st.st_mode) | stat.S_IRWXU)
    return st


def _swap_in(tmp: Path, target: Path) -> None:
    """Make ``tmp`` the folder ``target``: the old set aside, the new one in, the old one removed.
    Between the two renames the folder is absent and its old set is the ``.old`` temporary beside
    it, which ``recover`` puts back if the run is cut there."""
    if not os.path.lexists(target):
        try:
            os.rename(tmp, target)
            return
        except OSError:
            if not os.path.lexists(target):
                raise
    aside = target.parent / temp_name(target.name, "old")
    os.rename(target, aside)
    try:
        os.rename(tmp, target)
    except OSError:
        os.rename(aside, target)
        raise
    remove_path(aside)


@contextmanager
def output_folder(path, owned: Iterable[str] = ("*",), inputs: Iterable = ()):
    """Build a folder's files as one set and swap it in on success (see the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
    owned : iterable of str, optional
        Name patterns of the files this command writes: an input file of such a name in the
        folder is refused. Which old files go with the old set is not decided by them: only the
        names this run writes and the unchanged files the previous run.json lists.
    inputs : iterable of paths, optional
        The command's input files.

    Yields
    ------
    FolderWriter

    Raises
    ------
    InputError
        As ``folder_target``.
    OutputError
        The folder cannot be written.
    """
    owned = tuple(owned)
    target = folder_target(path, owned, inputs)
    shown = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        recover(target)
        tmp = target.parent / temp_name(target.name, "part")
        os.mkdir(tmp)
        old = _like_old(target, tmp)
    except OSError as e:
        raise cannot_write(shown, e) from e
    try:
        writer = FolderWriter(tmp, shown)
        yield writer
        _record_files(tmp, writer.names)
        with stops.held():
            if target.is_dir():
                _carry_over(target, tmp)
            if old is not None:
                if getattr(os, "geteuid", lambda: -1)() == 0 and old.st_uid != 0:  # root's files: the user's
                    for name in writer.names:
                        _chown(tmp / name, old.st_uid, old.st_gid)
                os.chmod(tmp, stat.S_IMODE(old.st_mode))
            _swap_in(tmp, target)
    except BaseException as e:
        with stops.held():
            remove_path(tmp)
        if isinstance(e, OSError):
            raise cannot_write(shown, e) from e
        raise
