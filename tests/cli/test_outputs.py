"""Atomic writes: whole files with the usual permissions, nothing left behind on failure."""
import os
import stat

import pytest

from mitlkit.errors import InputError
from mitlkit.outputs import write_atomic


def test_writes_whole_file_with_umask_mode(tmp_path):
    p = write_atomic(tmp_path / "out.txt", "hello")
    assert p.read_text() == "hello"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
    write_atomic(p, b"bytes")
    assert p.read_bytes() == b"bytes"


def test_missing_directory_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as info:
        write_atomic(tmp_path / "nope" / "out.txt", "x")
    assert "does not exist" in str(info.value)


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(TypeError):
        write_atomic(target, 12345)  # not str/bytes: the write fails half way
    assert target.read_text() == "old"
    assert [f.name for f in tmp_path.iterdir()] == ["out.txt"]


def test_output_file_policy(tmp_path):
    from mitlkit.outputs import check_output_dir, check_output_file, make_output_dir

    (tmp_path / "afile").write_text("x")
    with pytest.raises(InputError, match="afile is a file, not a directory"):
        check_output_file(tmp_path / "afile" / "deeper" / "x.png", "--plot")
    with pytest.raises(InputError, match="empty path"):
        check_output_file("", "-o")
    with pytest.raises(InputError, match="is a directory"):
        check_output_file(tmp_path, "-o")
    out = tmp_path / "new" / "out"
    check_output_dir(out)
    assert not (tmp_path / "new").exists()  # checked, not yet made
    # a file in the directory the command creates, or in one of its parents, is fine ...
    assert check_output_file(out / "x.png", "--plot", creates=out) == out / "x.png"
    assert check_output_file(tmp_path / "new" / "x.png", "--plot", creates=out)
    # ... but not in a subdirectory that nothing creates
    with pytest.raises(InputError, match="does not exist"):
        check_output_file(out / "sub" / "x.png", "--plot", creates=out)
    assert make_output_dir(out).is_dir()
    with pytest.raises(InputError, match="exists and is not a directory"):
        check_output_dir(tmp_path / "afile")
