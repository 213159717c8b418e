"""Where an output may go, checked before the work whose result it holds.

An output path names a regular file (new or existing, replaced whole by
:func:`~passive_arm.export.atomic_write`), or a stream: a character or block device
(``/dev/null``) or a named pipe, which is written directly, since renaming a file onto it would
replace the device or the pipe instead of writing to it. A symbolic link is followed to the file
it names, which gets the new data while the link stays a link. Anything else (a folder, a socket)
is refused, as is a folder or a file that cannot be written, with the reason and what to do.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from passive_arm.exceptions import InvalidTypeError, OutputPathError

STDOUT = "-"
"""The path that means standard output for a CSV."""


@dataclass(frozen=True)
class OutputTarget:
    """A checked output: ``path`` as given (for messages), ``real`` the file it names once
    symbolic links are followed, ``stream`` whether it is a device or a named pipe (written
    directly) rather than a regular file (written beside it and renamed into place)."""

    path: Path
    real: Path
    stream: bool


def output_target(path: str | os.PathLike[str]) -> OutputTarget:
    """``path`` checked as an output, refused with :class:`OutputPathError` if it is a folder, a
    socket, in a folder that does not exist or cannot be written, or not writable itself."""
    given = path_of(path)
    real = Path(os.path.realpath(given))
    try:
        mode = os.stat(real).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as error:
        raise OutputPathError(given, error.strerror or str(error)) from None
    if mode is None or stat.S_ISREG(mode):
        _check_folder_writable(given, real.parent)
        if mode is not None and not os.access(real, os.W_OK):
            raise OutputPathError(given, "the file is read-only", "choose another name")
        return OutputTarget(given, real, stream=False)
    if stat.S_ISDIR(mode):
        raise OutputPathError(given, "it is a folder", "give a file name inside it")
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) or stat.S_ISFIFO(mode):
        if not os.access(real, os.W_OK):
            raise OutputPathError(given, "permission denied")
        return OutputTarget(given, real, stream=True)
    raise OutputPathError(given, "it is neither a file, a device nor a named pipe")


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path once :func:`output_target` has accepted it."""
    return output_target(path).path


def check_output_folder(folder: str | os.PathLike[str]) -> Path:
    """``folder`` as a Path if it is a folder that can be written, or can be created (its nearest
    existing parent is a writable folder), else :class:`OutputPathError`."""
    given = path_of(folder)
    real = Path(os.path.realpath(given))
    existing = real
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        where = "it" if existing == real else f"'{existing}'"
        raise OutputPathError(given, f"{where} is a file, not a folder", "choose a folder")
    _check_folder_writable(given, existing)
    return given


def check_distinct_outputs(
    outputs: Mapping[str, object], inputs: Mapping[str, object] | None = None
) -> None:
    """Refuse two outputs that name the same file, or an output that names one of the
    ``inputs`` (which it would overwrite); both map an option's name to its path (None: not
    given; ``"-"``, standard output, is never a file)."""
    files = {name: path_of(p) for name, p in outputs.items() if p is not None and str(p) != STDOUT}
    names = list(files)
    for k, first in enumerate(names):
        for second in names[k + 1 :]:
            if _same_file(files[first], files[second]):
                raise OutputPathError(
                    files[first], f"{first} and {second} name the same file", "give two names"
                )
    for name, path in files.items():
        for source, source_path in (inputs or {}).items():
            if source_path is not None and _same_file(path, path_of(source_path)):
                raise OutputPathError(
                    path,
                    f"{name} names the input of {source}, which it would overwrite",
                    f"give {name} another name",
                )


def path_of(path: object) -> Path:
    """``path`` as a Path if it is a str or a path, else :class:`InvalidTypeError`."""
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidTypeError("path", path, "a str or a pathlib.Path", "give a file name")
    return Path(path)


def _same_file(first: Path, second: Path) -> bool:
    """Whether two paths name one file: the same inode if both exist, else the same path once
    symbolic links are followed."""
    try:
        return os.path.samefile(first, second)
    except OSError:
        return os.path.realpath(first) == os.path.realpath(second)


def _check_folder_writable(given: Path, folder: Path) -> None:
    """Refuse ``given`` unless a file can be created in ``folder``: tried, not inferred from the
    permission bits (which do not bind root, nor tell of a read-only mount)."""
    if not folder.is_dir():
        missing = given.parent if not given.parent.is_dir() else folder
        raise OutputPathError(given, f"folder '{missing}' does not exist")
    try:
        descriptor, probe = tempfile.mkstemp(dir=folder, prefix=".passive-arm-probe-")
    except OSError as error:
        reason = error.strerror or str(error)
        raise OutputPathError(given, f"folder '{folder}' cannot be written ({reason})") from None
    os.close(descriptor)
    os.unlink(probe)
