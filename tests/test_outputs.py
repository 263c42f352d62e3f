"""The atomic writer (vulturenav.outputs) where a rename would be wrong: file descriptors, read-only folders, long names."""

import os
import subprocess
import sys

import pytest

from vulturenav.outputs import replacing, write_text


def test_dev_stdout_redirected_to_a_file_is_written_in_place_not_renamed_over(tmp_path):
    log = tmp_path / "log.txt"
    log.write_text("earlier lines\n")
    inode = log.stat().st_ino
    code = ("import sys; print('before', flush=True); from vulturenav.outputs import write_text; "
            "write_text('/dev/stdout', 'JSON\\n'); print('after', flush=True)")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    with log.open("a") as fh:  # `... --json /dev/stdout >> log.txt`
        subprocess.run([sys.executable, "-c", code], stdout=fh, check=True, env=env)
    # as open('/dev/stdout', 'w') does (it truncates); a rename orphaned the shell's file and 'after' with it
    assert log.stat().st_ino == inode and log.read_text() == "JSON\nafter\n" and os.listdir(tmp_path) == ["log.txt"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes any folder")
def test_a_writable_file_in_a_read_only_folder_is_written_in_place(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    target = folder / "out.json"
    target.write_text("old")
    folder.chmod(0o555)
    try:
        write_text(target, "new")
        assert target.read_text() == "new" and os.listdir(folder) == ["out.json"]
    finally:
        folder.chmod(0o755)


def test_a_long_non_ascii_name_gets_a_temporary_name_the_system_accepts(tmp_path):
    target = tmp_path / ("😀" * 62 + ".png")  # 252 bytes: a legal name; its temporary twin must be one too
    with replacing(target) as tmp:
        assert tmp.suffix == ".png" and len(os.fsencode(tmp.name)) <= 255
        tmp.write_bytes(b"x")
    assert target.read_bytes() == b"x" and os.listdir(tmp_path) == [target.name]


def test_ctrl_c_while_writing_leaves_no_scrap_and_the_old_file(tmp_path):
    target = tmp_path / "out.gif"
    target.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt):
        with replacing(target) as tmp:
            tmp.write_bytes(b"half")
            raise KeyboardInterrupt
    assert target.read_bytes() == b"old" and os.listdir(tmp_path) == ["out.gif"]


def test_two_outputs_into_one_device_are_not_refused_as_the_same_file():
    from typer.testing import CliRunner

    from vulturenav.cli import app

    for device in (os.devnull, "/dev/stdout"):  # discard both, or print both
        res = CliRunner().invoke(app, ["run", "paper-map1", "--planner", "straight", "--max-steps", "3",
                                       "--json", device, "--html", device])
        assert res.exit_code == 0, res.output
        assert "also the --json output" not in res.output



def test_a_file_that_cannot_be_renamed_over_a_bind_mount_is_copied_into(tmp_path, monkeypatch):
    import errno

    import vulturenav.outputs as outputs

    def busy(src, dst):  # what rename(2) says over a file bind-mounted into a container (docker -v out.json:...)
        raise OSError(errno.EBUSY, os.strerror(errno.EBUSY), str(dst))

    target = tmp_path / "out.json"
    target.write_text("old")
    inode = target.stat().st_ino
    monkeypatch.setattr(outputs.os, "replace", busy)
    write_text(target, "new")
    assert target.read_text() == "new" and target.stat().st_ino == inode and os.listdir(tmp_path) == ["out.json"]
