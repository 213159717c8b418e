"""The README as a newcomer runs it: every Python block, in order, in one fresh interpreter, and
every command line.

**Python blocks.** Every fenced ``python`` block (indented ones too) is taken in the order of the
README and run as one script by a fresh interpreter in a temporary folder, as a reader pasting
them one after the other would. A block that cannot run anywhere but on the reader's own robot
starts with the line ``# sketch: <reason>`` and is skipped, by name; no other block is. The
blocks are written small enough to run here in seconds; where the study they stand for is
larger, the block's comments say its size and time.

**Command lines.** Every ``passive-arm ...`` line of a code block and every inline
``passive-arm ...`` of the prose is taken. A line with a placeholder (``FILE.html``, ``KIND``,
``…``) shows a syntax: its command and options must exist. Every other line runs in-process
(``passive_arm.cli.main``), in the README's order, in one temporary folder (a line may read what
an earlier one wrote) where ``urdf/`` is the repository's folder (as in a clone); ``$(...)`` is
expanded by the shell first. Long lines run with the small sizes
of :data:`SMALL` (the README states the full sizes' times, measured), and the lines of
:data:`ELSEWHERE` are run in full by the tests named there.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

import passive_arm
from passive_arm._cli_parser import build_parser
from passive_arm.cli import main
from passive_arm.model import load_arm

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
SKETCH = "# sketch:"

SMALL: tuple[tuple[str, str, str], ...] = (
    (r"--runs \d+", "--runs 1", "one plant instead of the line's hundreds"),
    (r"^(passive-arm sweep robustness(?!.*--runs).*)$", r"\1 --runs 1", "one, not 100"),
    (r"--grid \d+ \d+", "--grid 3 2", "six goals instead of the line's 41 x 41"),
    (r" --workers \d+", "", "in-process: tests/test_sweeps.py runs sweeps on local clusters"),
    (r"^(passive-arm track\b.*)$", r"\1 --t-end 0.2", "a 0.2 s run, not the plan's 10 s"),
    (r"--combined \d+ --hostile \d+", "--combined 1 --hostile 1", "one plant each, not 1000"),
    (r"^(passive-arm robustness --benchmark\b.*)$", r"\1 --steps 2", "2 levels per axis, not 21"),
    (r"^(passive-arm robustness\b.*)$", r"\1 --scenarios exact --controllers flat", "1 run"),
    (r"^(passive-arm robustness\b.*)$", r"\1 --dt 0.01 --control-period 0.01", "at 100 Hz"),
    (
        r"--controller robust",
        "--controller flat",
        "the robust controller's runs (15 s of CPU for one here) are tested by "
        "tests/test_robust.py and, in sweeps, by tests/test_sweeps.py",
    ),
)
"""(pattern, replacement, why): how the long lines are made small here."""

PYTHON_SMALL: tuple[tuple[str, str], ...] = (
    ("track(plan, TRACKING_START)", "track(plan, TRACKING_START, t_end=1.0)"),
    ("control_period=1e-3, plant=heavy)", "control_period=1e-3, plant=heavy, t_end=1.0)"),
    ('objective="torque", margin=0.05)', 'objective="torque", margin=0.05, max_evaluations=30)'),
    (
        "run = simulate(controller, q0, qd0, 10.0, bench)",
        "run = simulate(controller, q0, qd0, 0.5, bench)",
    ),
    ("run.error_at(10.0), run.events[0].kind", "run.error_at(0.5), run.events"),
    ("sweeps.robustness_cases(8,", "sweeps.robustness_cases(2,"),
    (
        "run_robustness_sweep(plan, cases)",
        "run_robustness_sweep(plan, cases, control_period=0.01, dt=0.01)",
    ),
)
"""(as written, as run here): the Python blocks' long calls made small, each found once: the
tracking runs end at 1 s instead of T = 10 s (the guard's stop at 0.662 s stays in), the
real-arm run of the robust controller at 0.5 s, the compensator search stops after 30 plans
instead of 400, the sweep has 2 plants instead of 8, sampled and integrated at 100 Hz instead of
1 kHz (its numbers change, not its table's form)."""

ELSEWHERE = {
    "demo": ("passive_arm.demo.run_demo", "tests/test_demo.py runs run_demo, all it does"),
    "ur5": ("passive_arm.demo.run_ur5_demo", "tests/test_cli.py::test_ur5_demo runs it"),
    "excite": ("passive_arm._cli_identify.run_excite", "tests/test_cli_identify.py runs it"),
    "identify": ("passive_arm._cli_identify.run_identify", "tests/test_cli_identify.py runs it"),
}
"""Commands run in full by another test (about 20 s of CPU each for the demo and for excite
here): their lines parse and pass the checks before the work, whose function is replaced by a
stand-in (identify's leaves the arm's own URDF at ``--out`` for the line that plans on it)."""

PLACEHOLDER = re.compile(r"…|\.\.\.|(?<![\w-])[A-Z][A-Z0-9_]*(?:\.[a-z]+)?(?![\w-])")


@dataclass(frozen=True)
class Block:
    """A fenced Python block: the README line where it starts and its code, unindented."""

    line: int
    code: str

    @property
    def sketch(self) -> str | None:
        """The reason given by a ``# sketch:`` first line, else None."""
        first = self.code.lstrip().splitlines()[0]
        return first[len(SKETCH) :].strip() if first.startswith(SKETCH) else None


def python_blocks(text: str) -> list[Block]:
    """The ```python blocks of ``text`` in order, each with its fence's indentation removed."""
    blocks, lines = [], text.splitlines()
    k = 0
    while k < len(lines):
        fence = re.match(r"^(\s*)```python\s*$", lines[k])
        if fence is None:
            k += 1
            continue
        indent, start, body = len(fence[1]), k + 1, []
        k += 1
        while not lines[k].strip().startswith("```"):
            body.append(lines[k][indent:])
            k += 1
        blocks.append(Block(start, "\n".join(body) + "\n"))
        k += 1
    return blocks


def command_lines(text: str) -> list[str]:
    """Every ``passive-arm`` command of ``text``: lines of indented or fenced code blocks (after
    a ``... &&``), without their comment, and inline code spans, in order, each once."""
    found: list[str] = []
    prose: list[str] = []
    in_fence = False
    for line in text.splitlines():
        if line.strip().startswith("```"):
            in_fence = not in_fence
            continue
        code = line[4:] if line.startswith("    ") and not in_fence else (line if in_fence else "")
        commands = [c.strip() for c in _commands(code.split("&&")[-1].split(" # ")[0])]
        if any(c.startswith("passive-arm ") for c in commands):
            found += [c for c in commands if c.startswith("passive-arm ")]
        elif not in_fence:
            prose.append(line)
    found += re.findall(r"`(passive-arm [a-z][^`]*)`", "\n".join(prose))
    return list(dict.fromkeys(" ".join(c.split()) for c in found))


def _commands(line: str) -> list[str]:
    """A shell line split at its ``;`` outside quotes and ``$(...)``."""
    parts, current, quote, depth = [], "", "", 0
    for char in line:
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "()":
            depth += 1 if char == "(" else -1
        elif char == ";" and depth == 0:
            parts.append(current)
            current = ""
            continue
        current += char
    return [*parts, current]


def _identify_stand_in(args: argparse.Namespace) -> int:
    """What ``identify --out`` leaves for the lines after it: the arm's own URDF."""
    shutil.copy(load_arm(args.robot).urdf_path, args.out)
    return 0


def _small(command: str) -> str:
    for pattern, replacement, _why in SMALL:
        command = re.sub(pattern, replacement, command)
    return command


def _expand(command: str, folder: Path) -> str:
    """``$(...)`` (quoted or not) replaced by what the shell prints for it."""
    while "$(" in command:
        start = command.index("$(")
        depth, end = 0, start + 1
        for end in range(start + 1, len(command)):
            depth += {"(": 1, ")": -1}.get(command[end], 0)
            if depth == 0:
                break
        inner = command[start + 2 : end]
        quoted = command[start - 1 : start] == '"' and command[end + 1 : end + 2] == '"'
        done = subprocess.run(
            ["bash", "-c", inner], cwd=folder, capture_output=True, text=True, check=True,
            env=_environment(),
        )  # fmt: skip
        first, last = (start - 1, end + 2) if quoted else (start, end + 1)
        command = command[:first] + shlex.quote(done.stdout.strip()) + command[last:]
    return command


def _environment() -> dict[str, str]:
    """This process's environment, with the package this test imports first on the path."""
    source = str(Path(passive_arm.__file__).resolve().parents[1])
    path = os.pathsep.join([source, *filter(None, [os.environ.get("PYTHONPATH")])])
    bin_folder = str(Path(sys.executable).parent)
    return {**os.environ, "PYTHONPATH": path, "MPLBACKEND": "Agg",
            "PATH": os.pathsep.join([bin_folder, os.environ.get("PATH", "")])}  # fmt: skip


BLOCKS = python_blocks(README.read_text(encoding="utf-8"))
COMMANDS = command_lines(README.read_text(encoding="utf-8"))


def test_the_readme_has_its_blocks_and_commands() -> None:
    assert len(BLOCKS) >= 8 and len(COMMANDS) >= 12
    sketches = [b for b in BLOCKS if b.sketch is not None]
    assert all(b.sketch for b in sketches), "a sketch says why it cannot run"
    assert len(sketches) <= 2, "only a real robot's loop or a user's own file is a sketch"


def test_every_python_block_runs_in_order_in_a_fresh_interpreter(tmp_path: Path) -> None:
    script = "\n".join(
        f"# README.md, line {b.line}\n{b.code}" for b in BLOCKS if b.sketch is None
    )  # fmt: skip
    for written, small in PYTHON_SMALL:
        assert script.count(written) == 1, f"the README no longer has {written!r}: update SMALL"
        script = script.replace(written, small)
    (tmp_path / "readme_blocks.py").write_text(script, encoding="utf-8")
    done = subprocess.run(
        [sys.executable, "readme_blocks.py"], cwd=tmp_path, capture_output=True, text=True,
        env=_environment(), timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Traceback" not in done.stderr


def _syntax(command: str) -> None:
    """A command shown with placeholders: its subcommands and options must exist."""
    words = command.split()[1:]
    parser = build_parser()
    actions = {a.dest: a for a in parser._actions}
    names = [w for w in words if re.fullmatch(r"[a-z][a-z0-9]*", w)]
    for name in names[:2]:
        choices = actions["command"].choices if "command" in actions else None
        if choices is None or name not in choices:
            break
        parser = choices[name]
        actions = {a.dest: a for a in parser._actions}
    options = {o for a in parser._actions for o in a.option_strings}
    for word in words:
        if word.startswith("--"):
            assert word.split("=")[0] in options, f"{command}: {word} is not an option"


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One folder for all the lines, as for a reader typing them one after the other (a line may
    read what an earlier one wrote); ``urdf/`` is the repository's, as in a clone."""
    path = tmp_path_factory.mktemp("readme")
    (path / "urdf").symlink_to(REPO / "urdf")
    return path


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_line_runs(
    command: str,
    folder: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    if PLACEHOLDER.search(re.sub(r"\$\(.*\)", "", command)):
        _syntax(command)
        return
    monkeypatch.chdir(folder)
    argv = shlex.split(_small(_expand(command, folder)))[1:]
    if argv[0] in ELSEWHERE:
        stand_in = _identify_stand_in if argv[0] == "identify" else (lambda *a, **k: 0)
        monkeypatch.setattr(ELSEWHERE[argv[0]][0], stand_in)
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 0, f"{' '.join(argv)}: {err[-2000:]}"
    assert "Traceback" not in err and "error:" not in err
