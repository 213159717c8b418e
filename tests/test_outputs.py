"""Outputs destroy nothing: devices, named pipes and symbolic links are written, not replaced;
an output that is an input, or cannot be written, is refused before any work.

The targets are made here, in a temporary folder (never the system's devices): a device node
needs root (``mknod``), so those tests are skipped elsewhere.
"""

from __future__ import annotations

import os
import socket
import stat
import threading
from pathlib import Path

import pytest

from passive_arm import PLAN_COLUMNS, export, load_arm, make_plant, outputs
from passive_arm.cli import main
from passive_arm.exceptions import InvalidScaleError, OutputPathError

ROOT = hasattr(os, "geteuid") and os.geteuid() == 0
needs_root = pytest.mark.skipif(not ROOT, reason="making a device node needs root")
not_root = pytest.mark.skipif(ROOT, reason="root writes read-only files and folders")

NULL, FULL = os.makedev(1, 3), os.makedev(1, 7)  # Linux's null and full character devices
HEADER = ",".join(PLAN_COLUMNS)


def _device(path: Path, number: int) -> Path:
    os.mknod(path, stat.S_IFCHR | 0o666, number)
    return path


def _no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    def refused(*_args: object, **_kwargs: object) -> None:
        raise AssertionError("the work started before the outputs were checked")

    for module in ("passive_arm.cli", "passive_arm._cli_sweep", "passive_arm.demo"):
        monkeypatch.setattr(f"{module}.load_arm", refused)


@needs_root
def test_a_device_is_written_to_and_stays_a_device(tmp_path: Path) -> None:
    null = _device(tmp_path / "null", NULL)
    assert main(["plan", "--samples", "5", "--out", str(null)]) == 0
    assert stat.S_ISCHR(null.stat().st_mode) and null.stat().st_rdev == NULL
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"]


@needs_root
def test_a_full_device_fails_with_its_reason_and_stays_a_device(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    full = _device(tmp_path / "full", FULL)
    assert main(["plan", "--samples", "2001", "--out", str(full)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"cannot write '{full}': No space left on device" in err
    assert stat.S_ISCHR(full.stat().st_mode) and full.stat().st_rdev == FULL


def test_a_named_pipe_gives_its_reader_the_csv(tmp_path: Path) -> None:
    pipe = tmp_path / "pipe"
    os.mkfifo(pipe)
    received: list[str] = []
    reader = threading.Thread(target=lambda: received.append(pipe.read_text()))
    reader.start()
    try:
        status = main(["plan", "--samples", "5", "--out", str(pipe)])
    finally:
        reader.join(timeout=30)
    assert status == 0 and stat.S_ISFIFO(pipe.stat().st_mode)
    lines = received[0].splitlines()
    assert lines[0] == HEADER and len(lines) == 6


def test_a_symbolic_link_is_followed_and_kept(tmp_path: Path) -> None:
    real = tmp_path / "data" / "plan.csv"
    real.parent.mkdir()
    real.write_text("the old plan\n")
    link = tmp_path / "latest.csv"
    link.symlink_to(real)
    assert main(["plan", "--samples", "5", "--out", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text().splitlines()[0] == HEADER
    assert sorted(p.name for p in real.parent.iterdir()) == ["plan.csv"]  # no partial file


def test_a_socket_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "s"
    with socket.socket(socket.AF_UNIX) as server:
        server.bind(str(path))
        with pytest.raises(OutputPathError, match="it is neither a file, a device nor a named"):
            outputs.output_target(path)


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["track", "--urdf", "{urdf}", "--out", "{urdf}"], "--out"),
        (["plan", "--urdf", "{urdf}", "--html", "{link}"], "--html"),
        (["sweep", "workspace", "--urdf", "{urdf}", "--out", "{urdf}"], "--out"),
        (
            ["sweep", "workspace", "--urdf", "{urdf}", "--out", "{tmp}/m.csv", "--plot", "{urdf}"],
            "--plot",
        ),
    ],
)
def test_an_output_that_is_an_input_is_refused_before_the_work(
    argv: list[str],
    option: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    urdf = tmp_path / "mine.urdf"
    urdf.write_text("<robot name='mine'/>\n")
    (tmp_path / "mine.html").symlink_to(urdf)  # another name for the same file
    _no_work(monkeypatch)
    names = {"{urdf}": str(urdf), "{link}": str(tmp_path / "mine.html"), "{tmp}": str(tmp_path)}
    for key, value in names.items():
        argv = [a.replace(key, value) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"{option} names the input of --urdf, which it would overwrite" in err
    assert urdf.read_text() == "<robot name='mine'/>\n"


def test_a_folder_that_cannot_be_written_is_refused_before_the_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """As a read-only mount would: creating a file there fails (whatever the permission bits
    say, which do not bind root)."""
    real_mkstemp = outputs.tempfile.mkstemp

    def read_only(*args: object, **kwargs: object) -> tuple[int, str]:
        if Path(str(kwargs.get("dir"))).resolve() == (tmp_path / "ro").resolve():
            raise PermissionError(13, "Permission denied")
        return real_mkstemp(*args, **kwargs)

    (tmp_path / "ro").mkdir()
    monkeypatch.setattr(outputs.tempfile, "mkstemp", read_only)
    _no_work(monkeypatch)
    for argv in (
        ["track", "--out", f"{tmp_path}/ro/run.csv"],
        ["track", "--html", f"{tmp_path}/ro/run.html"],
        ["sweep", "robustness", "--out", f"{tmp_path}/ro/runs.csv"],
        ["sweep", "workspace", "--out", f"{tmp_path}/m.csv", "--plot", f"{tmp_path}/ro/m.png"],
        ["demo", "--out", f"{tmp_path}/ro"],
        ["ur5", "--out", f"{tmp_path}/ro/new/folder"],
    ):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "cannot be written (Permission denied)" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ro"]


@not_root
def test_a_read_only_folder_and_file_are_refused(tmp_path: Path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    (folder / "old.csv").write_text("old\n")
    (folder / "old.csv").chmod(0o444)
    folder.chmod(0o555)
    try:
        with pytest.raises(OutputPathError, match="cannot be written"):
            outputs.output_target(folder / "new.csv")
        with pytest.raises(OutputPathError, match="cannot be written"):
            outputs.check_output_folder(folder / "sub")
    finally:
        folder.chmod(0o755)
    with pytest.raises(OutputPathError, match="the file is read-only"):
        outputs.output_target(folder / "old.csv")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--html", "{tmp}/run.png"], "the scene is an HTML page; end the name with .html"),
        (["track", "--html", "-"], "the scene cannot go to standard output"),
        (["demo", "--out", "{tmp}/a.csv"], "it is a file, not a folder; choose a folder"),
        (["sweep", "workspace", "--out", "{tmp}/m.csv", "--plot", "-"], "a figure cannot go to"),
    ],
)
def test_outputs_of_an_unknown_format_or_kind_are_refused_before_the_work(
    argv: list[str],
    message: str,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    (tmp_path / "a.csv").write_text("a file\n")
    _no_work(monkeypatch)
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


def test_a_direct_write_that_fails_keeps_the_reason() -> None:
    """An error while writing a stream (the full device's ENOSPC) is an OutputPathError."""
    target = outputs.OutputTarget(Path("/x"), Path("/nonexistent/x"), stream=True)
    with (
        pytest.raises(OutputPathError, match="No such file or directory"),
        export._direct(target, binary=False) as handle,
    ):
        handle.write("never")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["track", "--t-end", "1e9"],
            "--t-end must be at most 10000 s at --dt 0.001 s (10000000 steps: a run keeps every "
            "step in memory, 210 bytes each, and 1e+12 steps would need 210 TB; shorten the run "
            "or lengthen --dt), got 1000000000.0",
        ),
        (["track", "--duration", "1e9"], "--duration (the run's end without --t-end) must be at"),
        (["track", "--t-end", "100", "--dt", "1e-6"], "at most 10 s at --dt 1e-06 s"),
        (
            ["plan", "--lock", "j=0", "--lock", "j=0.5"],
            "argument --lock: joint 'j' is locked twice (0 and 0.5); lock each joint once",
        ),
    ],
)
def test_runs_too_long_to_hold_and_twice_locked_joints_are_refused_up_front(
    argv: list[str],
    message: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    _no_work(monkeypatch)
    try:
        status = main(argv)
    except SystemExit as exit_:  # argparse's own refusals
        status = int(str(exit_.code))
    assert status == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e4, 1e-4])
def test_a_mass_scale_far_from_one_is_refused_as_a_scale_not_blamed_on_the_urdf(
    scale: float,
) -> None:
    arm = load_arm("rrr")
    with pytest.raises(InvalidScaleError) as info:
        make_plant(arm, mass_scale=scale)
    message = str(info.value)
    assert "scales must lie within [0.001, 1000]" in message and "URDF" in message
    assert "<inertial>" not in message and "singular" not in message
    with pytest.raises(InvalidScaleError, match="must lie within"):
        make_plant(arm, K_scale=scale)
    assert make_plant(arm, mass_scale=1e3).describe().startswith("Pinocchio ABA (mass x1000")
