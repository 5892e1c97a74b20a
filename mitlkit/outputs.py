"""Output paths, one policy for every command, and atomic writes.

The policy (README.md, "Output files"):

- every output path is checked *before* the command's work, so a bad path fails in a moment with
  exit 2 and nothing written;
- an empty path is an error (it never means standard output);
- an output *directory* (`plan -o DIR`, `abstract -o DIR`) may be missing: it is created, with its
  missing parents, when the results are written; an existing non-directory there is an error;
- an output *file* (`compile -o FILE`, `check -o FILE`, `--plot FILE`) must lie in an existing
  directory (or in the output directory the same command creates); a directory there is an error;
- a path component that is a regular file (`afile/d` with `afile` a file) is an error naming it;
- files are written atomically: readers see the old file or the whole new one, never a part.

Examples:
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> (d / "afile").write_text("x")
    1
    >>> check_output_dir(d / "afile" / "out", "-o")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mitlkit.errors.InputError: -o .../afile/out: .../afile is a file, not a directory
"""
from __future__ import annotations

import os
from pathlib import Path

from .errors import InputError

__all__ = ["check_output_file", "check_output_dir", "make_output_dir", "write_atomic", "check_output_path"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _nonempty(path: str | Path, option: str) -> Path:
    if str(path) == "":
        raise InputError(option, "an empty path; give a file or directory name")
    return Path(path)


def _where(option: str, p: Path) -> str:
    return f"{option} {p}" if option != str(p) else option


def _check_ancestors(p: Path, option: str) -> None:
    """Refuse when the nearest existing ancestor of `p` is not a directory, or is not writable."""
    for parent in p.parents:
        if parent.exists() or parent.is_symlink():
            if not parent.is_dir():
                raise InputError(_where(option, p), f"{parent} is a file, not a directory")
            if not os.access(parent, os.W_OK | os.X_OK):
                raise InputError(_where(option, p), f"permission denied in {parent}")
            return


def check_output_dir(path: str | Path, option: str = "-o") -> Path:
    """`path` as a Path if it is a directory, or can be created as one with its missing parents.

    Raises:
        InputError: `path` is empty, exists and is not a directory, or lies under a regular file.
    """
    p = _nonempty(path, option)
    if p.exists() and not p.is_dir():
        raise InputError(_where(option, p), "exists and is not a directory")
    if not p.exists():
        _check_ancestors(p, option)
    return p


def make_output_dir(path: str | Path, option: str = "-o") -> Path:
    """Create the output directory `path` (and its missing parents) after `check_output_dir`."""
    p = check_output_dir(path, option)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(_where(option, p), f"cannot create the directory: {e.strerror or e}") from None
    return p


def check_output_file(path: str | Path, option: str = "-o", *, creates: str | Path | None = None) -> Path:
    """`path` as a Path if a file can be written there: its directory exists (or is `creates`, an
    output directory the same command makes, or one of the parents made with it) and it is no
    directory.

    Raises:
        InputError: `path` is empty or a directory, its directory is missing, or a component of it is
            a regular file.
    """
    p = _nonempty(path, option)
    if p.is_dir():
        raise InputError(_where(option, p), "is a directory; give a file name")
    directory = p.parent
    if creates is not None:  # `creates` and its missing parents are made before the file is written
        made = Path(creates).resolve()
        if directory.resolve() == made or directory.resolve() in made.parents:
            return p
    if not directory.is_dir():
        _check_ancestors(p, option)
        raise InputError(_where(option, p), f"directory {directory} does not exist")
    return p


def check_output_path(path: str | Path) -> Path:
    """`check_output_file` for a path named by itself in messages."""
    return check_output_file(path, str(path))


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write `data` to `path` so that readers see the old file or the whole new one, never a part.

    Raises:
        InputError: the path is not a writable file location (see `check_output_file`).
    """
    import tempfile  # here: building the CLI's parser does not need it

    p = check_output_path(path)
    directory = p.parent
    mode = "wb" if isinstance(data, bytes) else "w"
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=directory)
    except OSError as e:
        raise InputError(str(p), f"cannot write: {e.strerror or e}") from None
    try:
        with os.fdopen(fd, mode, **({} if isinstance(data, bytes) else {"encoding": "utf-8"})) as fh:
            fh.write(data)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, p)
    except BaseException as e:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(e, OSError):
            raise InputError(str(p), f"cannot write: {e.strerror or e}") from None
        raise
    return p
