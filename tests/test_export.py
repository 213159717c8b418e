"""Outputs are never half-written: atomic files, streamed CSVs, bounded sample counts."""

from __future__ import annotations

import dataclasses
import errno
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from passive_arm import PLAN_COLUMNS, REST_TO_REST, export, plots
from passive_arm.cli import main
from passive_arm.exceptions import InvalidSamplesError, OutputPathError, PassiveArmError
from passive_arm.export import atomic_write, stream_plan_csv, write_plan_csv
from passive_arm.model import Arm
from passive_arm.sweeps import SweepTable, WorkspaceRow
from passive_arm.trajectory import MAX_SAMPLES

OLD = "the previous file\n"


def _disk_full_after_one_block(monkeypatch: pytest.MonkeyPatch) -> None:
    """The CSV writer writes one block, then the disk is full."""
    write_rows = export._write_rows
    calls = {"n": 0}

    def failing(handle, table):
        calls["n"] += 1
        if calls["n"] > 1:
            raise OSError(errno.ENOSPC, "No space left on device")
        write_rows(handle, table)

    monkeypatch.setattr(export, "_write_rows", failing)
    monkeypatch.setattr(export, "CSV_BLOCK", 10)


def _only(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_a_failed_write_leaves_the_old_file_and_no_partial_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, rrr: Arm
) -> None:
    target = tmp_path / "plan.csv"
    target.write_text(OLD)
    _disk_full_after_one_block(monkeypatch)
    with pytest.raises(OutputPathError, match="No space left on device") as caught:
        stream_plan_csv(REST_TO_REST.plan(rrr), 101, target)
    assert isinstance(caught.value, PassiveArmError)
    assert target.read_text() == OLD
    assert _only(tmp_path) == ["plan.csv"]


def test_the_cli_reports_a_full_disk_in_one_line_and_keeps_the_old_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "plan.csv"
    target.write_text(OLD)
    _disk_full_after_one_block(monkeypatch)
    assert main(["plan", "--samples", "101", "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err
    assert target.read_text() == OLD and _only(tmp_path) == ["plan.csv"]


def test_an_interrupted_write_leaves_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "scene.html"
    target.write_text(OLD)
    with pytest.raises(KeyboardInterrupt), atomic_write(target) as handle:
        handle.write("half a page")
        raise KeyboardInterrupt
    assert target.read_text() == OLD and _only(tmp_path) == ["scene.html"]


def test_a_failed_figure_leaves_the_old_png(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "fig.png"
    target.write_bytes(b"old png")
    fig = Figure()

    def failing(handle, **_options):
        handle.write(b"\x89PNG half")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(fig, "savefig", failing)
    with pytest.raises(OutputPathError):
        plots.save_figure(fig, target)
    assert target.read_bytes() == b"old png" and _only(tmp_path) == ["fig.png"]
    assert plots.save_figure(Figure(), target).read_bytes().startswith(b"\x89PNG")


def test_a_new_file_gets_the_usual_permissions(tmp_path: Path) -> None:
    with atomic_write(tmp_path / "a.csv") as handle:
        handle.write("t\n")
    assert (tmp_path / "a.csv").stat().st_mode & 0o644 == 0o644


def test_the_streamed_csv_is_the_sampled_plan(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, rrr: Arm
) -> None:
    plan = REST_TO_REST.plan(rrr)
    write_plan_csv(plan.sample(plan.times(257)), tmp_path / "whole.csv")
    monkeypatch.setattr(export, "CSV_BLOCK", 10)
    stream_plan_csv(plan, 257, tmp_path / "blocks.csv")
    assert (tmp_path / "whole.csv").read_text() == (tmp_path / "blocks.csv").read_text()


def test_an_absurd_number_of_samples_is_refused_before_allocating(
    rrr: Arm, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = REST_TO_REST.plan(rrr)
    for samples in (MAX_SAMPLES + 1, 10**15):
        with pytest.raises(InvalidSamplesError, match=f"samples must be at most {MAX_SAMPLES}"):
            plan.times(samples)
    with pytest.raises(InvalidSamplesError, match=r"samples must be an integer, got 10\.5"):
        plan.times(10.5)
    with pytest.raises(SystemExit):
        main(["plan", "--samples", "1000000000000", "--out", "x.csv"])
    assert f"samples must be at most {MAX_SAMPLES}" in capsys.readouterr().err


def test_out_dash_writes_the_csv_to_standard_output(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--samples", "5", "--out", "-"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0] == ",".join(PLAN_COLUMNS) and len(lines) == 6
    assert np.array([float(v) for v in lines[-1].split(",")])[0] == 10.0
    assert "min |gamma|" in captured.err


def test_out_and_html_must_be_two_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    same = str(tmp_path / "x")
    assert main(["plan", "--out", same, "--html", same]) == 2
    assert "--out and --html name the same file" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_an_interrupted_demo_leaves_its_folder_as_it_was(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from passive_arm import demo

    out = tmp_path / "demo"
    out.mkdir()
    (out / "rest_to_rest.csv").write_text(OLD)

    def interrupted(*_args: object, **_options: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(demo, "track", interrupted)  # after the plan CSVs and figures
    with pytest.raises(KeyboardInterrupt):
        demo.run_demo(out, progress=None)
    assert _only(out) == ["rest_to_rest.csv"] and (out / "rest_to_rest.csv").read_text() == OLD


def test_a_staged_folder_moves_its_files_in_at_the_end(tmp_path: Path) -> None:
    with export.staged_folder(tmp_path / "new" / "folder") as stage:
        (stage / "a.csv").write_text("t\n")
        assert not (tmp_path / "new" / "folder" / "a.csv").exists()
    assert _only(tmp_path / "new" / "folder") == ["a.csv"]


def test_a_sweep_table_is_written_whole_or_not_at_all(tmp_path: Path) -> None:
    """A sweep's CSV goes through the same temporary file: interrupted after its header, the
    old table stays as it was and no partial file is left."""
    target = tmp_path / "map.csv"
    target.write_text("old table\n")
    row = WorkspaceRow(0, 0.5, 1.0, 0.0, 1.5, 2.0, 0.0, 10.0, True, "", "", 0.1, 1.0, 2.0, 0.0)

    class Interrupting(float):
        def __repr__(self) -> str:
            raise KeyboardInterrupt

    broken = dataclasses.replace(row, min_gamma=Interrupting(0.1))
    with pytest.raises(KeyboardInterrupt):
        SweepTable((row, broken)).write_csv(target)
    assert target.read_text() == "old table\n"
    assert [p.name for p in tmp_path.iterdir()] == ["map.csv"]
    SweepTable((row,)).write_csv(target)
    assert target.read_text().splitlines()[0].startswith("index,start_x,")
