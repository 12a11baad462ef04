"""feedsim.outputs: checks before work, atomic writes with the umask's mode, cleanup on errors and SIGTERM."""

from __future__ import annotations

import os
import signal

import pytest

from feedsim import outputs
from feedsim.errors import InputError, Terminated


@pytest.fixture
def umask():
    def set_mask(mask: int) -> None:
        os.umask(mask)

    old = os.umask(0o022)
    os.umask(old)
    yield set_mask
    os.umask(old)


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_atomic_write_mode_follows_umask(tmp_path, umask, mask, mode):
    umask(mask)
    target = tmp_path / "a.bin"
    with outputs.atomic_write(target) as fh:
        fh.write(b"data")
    assert target.read_bytes() == b"data"
    assert target.stat().st_mode & 0o777 == mode
    assert not list(tmp_path.glob(".*"))


def test_atomic_write_failure_keeps_target_and_removes_temp(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    with pytest.raises(ZeroDivisionError), outputs.atomic_write(target, "w") as fh:
        fh.write("new, half written")
        1 / 0  # noqa: B018
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]
    assert outputs.pending_files() == []


def test_atomic_path_for_libraries_that_want_a_name(tmp_path):
    target = tmp_path / "f.png"
    with outputs.atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".f.png.") and tmp.suffix == ".tmp"
        tmp.write_bytes(b"png")
    assert target.read_bytes() == b"png"


@pytest.mark.parametrize(
    ("name", "fragment"),
    [("d", "is a directory"), ("missing/x.bin", "does not exist"), ("file/x.bin", "is not a folder")],
)
def test_check_writable_refuses(tmp_path, name, fragment):
    (tmp_path / "d").mkdir()
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match=fragment) as info:
        outputs.check_writable(tmp_path / name, what="--out")
    assert str(tmp_path / name) in str(info.value)  # the message names the path


def test_check_writable_proc_and_suffix(tmp_path):
    with pytest.raises(InputError, match="cannot write in /proc"):
        outputs.check_writable("/proc/x.mcap")
    with pytest.raises(InputError, match=r"expected a \.mcap file"):
        outputs.check_writable(tmp_path / "x.txt", suffixes=(".mcap",))
    assert outputs.check_writable(tmp_path / "ok.mcap", suffixes=(".mcap",)) == tmp_path / "ok.mcap"
    assert list(tmp_path.iterdir()) == []  # the probe file is gone


def test_feedsim_folders_are_created_user_folders_are_not(tmp_path, monkeypatch):
    import feedsim.paths as paths

    monkeypatch.setattr(paths, "RECORDINGS_DIR", tmp_path / "recordings")
    outputs.check_writable(tmp_path / "recordings" / "sub" / "r.mcap")
    assert (tmp_path / "recordings" / "sub").is_dir()
    with pytest.raises(InputError, match="does not exist"):
        outputs.check_writable(tmp_path / "mine" / "r.mcap")


def test_sigterm_unwinds_and_removes_the_temporary_file(tmp_path):
    target = tmp_path / "r.bin"
    target.write_bytes(b"old")
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated), outputs.sigterm_unwinds(), outputs.atomic_write(target) as fh:
        fh.write(b"new")
        os.kill(os.getpid(), signal.SIGTERM)
        signal.pause()  # the handler raises here
    assert target.read_bytes() == b"old"
    assert list(tmp_path.iterdir()) == [target]
    assert signal.getsignal(signal.SIGTERM) == before  # restored for in-process callers
