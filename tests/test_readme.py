"""The README runs as written: every ``$ marineopt ...`` block, compared with its output.

Each fenced block of ``README.md`` that holds ``$ marineopt ...`` lines (``\\``
continuations joined, ``# comments`` dropped, ``> FILE`` redirects stdout into FILE)
is one test case, run in order in a fresh scratch directory with click's ``CliRunner``
(in-process). What the README prints under each command is compared with the real
output (stdout and stderr interleaved, as a terminal shows them):

* a line ``...`` stands for any number of real lines (the README's elision);
* JSON (the shown text starts with ``{`` or ``[``) is compared key by key, the key
  sets equal; an array shown as a few items and then ``...`` is compared on those
  items; floats to the printed digits (at most 12 significant: libm's last digits
  differ between machines);
* other text is compared line by line with runs of spaces collapsed (column widths
  follow the numbers) and token by token: words exactly, integers exactly, decimals
  to one unit of the last digit the README prints (a rounding flip between machines
  passes, anything else fails); a table rule matches a rule of any width, and ``...``
  inside a line (a shortened cell) matches any text;
* a command whose shown output contains ``Error:`` must exit non-zero, any other 0;
* every file the command names with ``--out``/``-o``/``--plot``/``--csv``/``>`` must
  exist afterwards and load (PNG, ``.npy``, meshes with PyVista/trimesh, TOML, CSV,
  a report directory's ``report.html``, a figures directory's PNGs).

These are regression checks: the shown outputs are marineopt's own. After the CLI
changes on purpose, regenerate the shown outputs (elisions kept) with::

    .venv/bin/python tests/test_readme.py --update     # rewrites README.md in place
    .venv/bin/python tests/test_readme.py --check      # what the test does, as a script

Blocks without a ``$`` prompt (``make ...`` lines, the layout tree) are not commands.
"""

from __future__ import annotations

import json
import math
import os
import re
import shlex
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
PROMPT = "$ marineopt"
ELISION = "..."
#: Options whose value is a file the command writes.
OUTPUT_OPTIONS = ("--out", "-o", "--plot", "--csv")
#: Significant digits to which full-precision JSON floats are compared (see the docstring).
JSON_DIGITS = 12

_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


# ---------------------------------------------------------------------------- parsing


@dataclass
class Command:
    """One ``$ marineopt`` command of a block and the output the README shows for it."""

    text: str                  # the command as written (continuations joined), for ids
    argv: list[str]            # arguments after ``marineopt``
    redirect: str | None       # ``> FILE``
    shown: list[str]           # the README's output lines (may contain ``...``)
    first_line: int            # 0-based README line index of the first output line
    end_line: int              # one past the last output line


@dataclass
class Block:
    """A fenced README block with at least one ``$ marineopt`` command."""

    start: int                 # line index of the opening fence
    commands: list[Command] = field(default_factory=list)

    @property
    def id(self) -> str:
        return self.commands[0].text


def parse(text: str) -> list[Block]:
    """Every fenced block with ``$ marineopt`` commands, in README order."""
    lines = text.split("\n")
    blocks: list[Block] = []
    i = 0
    while i < len(lines):
        if not lines[i].startswith("```"):
            i += 1
            continue
        end = next(j for j in range(i + 1, len(lines)) if lines[j].startswith("```"))
        block = Block(start=i)
        j = i + 1
        while j < end:
            if not lines[j].startswith(PROMPT):
                j += 1
                continue
            cmd = lines[j][2:]
            while cmd.rstrip().endswith("\\") and j + 1 < end:
                j += 1
                cmd = cmd.rstrip()[:-1] + " " + lines[j].strip()
            j += 1
            out_start = j
            while j < end and not lines[j].startswith("$ "):
                j += 1
            words = shlex.split(cmd, comments=True)
            redirect = None
            if ">" in words:
                k = words.index(">")
                redirect = words[k + 1]
                words = words[:k] + words[k + 2:]
            block.commands.append(Command(
                text=" ".join(cmd.split("#")[0].split()), argv=words[1:], redirect=redirect,
                shown=lines[out_start:j], first_line=out_start, end_line=j))
        if block.commands:
            blocks.append(block)
        i = end + 1
    return blocks


def output_files(cmd: Command) -> list[str]:
    """The files a command says it writes."""
    files = [cmd.argv[k + 1] for k, a in enumerate(cmd.argv[:-1]) if a in OUTPUT_OPTIONS]
    files += [a.split("=", 1)[1] for a in cmd.argv
              if "=" in a and a.split("=", 1)[0] in OUTPUT_OPTIONS]
    return files + ([cmd.redirect] if cmd.redirect else [])


# -------------------------------------------------------------------------- running


@dataclass
class Ran:
    output: str                # stdout and stderr interleaved
    stdout: str
    exit_code: int
    exception: BaseException | None


def run(cmd: Command) -> Ran:
    """Run one command in the current directory, in-process. The scratch directory's own
    path is removed from what it prints (an absolute path the CLI echoes is reported
    relative to it, as a user running in that directory would read it)."""
    from click.testing import CliRunner

    from marineopt.cli.main import main

    res = CliRunner().invoke(main, cmd.argv, prog_name="marineopt", catch_exceptions=True)
    exc = None if isinstance(res.exception, SystemExit) else res.exception

    def local(text: str) -> str:
        for d in {str(Path.cwd()), str(Path.cwd().resolve())}:
            text = text.replace(d + os.sep, "")
        return text

    if cmd.redirect:
        Path(cmd.redirect).write_text(res.stdout, encoding="utf-8")
        # what a terminal shows: only stderr
        return Ran(local(res.stderr), res.stdout, res.exit_code, exc)
    return Ran(local(res.output), local(res.stdout), res.exit_code, exc)


def check_file(path: str) -> str | None:
    """None if PATH (or the numbered sequence it names) exists and loads; else why not."""
    p = Path(path)
    if re.search(r"%0?\d*d", p.name):  # a frame pattern (render --frames): its files
        paths = sorted(p.parent.glob(re.sub(r"%0?\d*d", "*", p.name)))
    else:
        paths = [p] if p.exists() else sorted(p.parent.glob(f"{p.stem}_*{p.suffix}"))
    if not paths:
        return f"{path}: not written"
    for q in paths:
        try:
            load(q)
        except Exception as exc:  # noqa: BLE001 - any failure to load is the finding
            return f"{q}: does not load ({type(exc).__name__}: {exc})"
    return None


def load(path: Path) -> None:
    """Load PATH with a reader for its kind (raises when it cannot)."""
    suffix = path.suffix.lower()
    if path.is_dir():  # a validation report, a sweep, or a directory of figure sheets
        sheets = sorted(path.glob("*.png"))
        if (path / "sweep.csv").is_file():  # a sweep's output directory (text columns too)
            import pandas as pd

            assert len(pd.read_csv(path / "sweep.csv")) > 0 and (path / "plots.png").is_file()
        elif not (path / "report.html").is_file() and not sheets:
            raise FileNotFoundError("no report.html or PNG in the directory")
        else:
            for sheet in sheets:
                load(sheet)
    elif suffix == ".png":
        import matplotlib.image

        img = matplotlib.image.imread(path)
        assert img.size and math.isfinite(float(img.mean()))
    elif suffix == ".npy":
        import numpy as np

        arr = np.load(path)
        assert arr.size and np.isfinite(arr).all()
    elif suffix in (".vtk", ".vts", ".vtp", ".vtu"):
        import pyvista

        assert pyvista.read(path).n_points > 0
    elif suffix in (".ply", ".obj", ".stl", ".glb"):
        import trimesh

        mesh = trimesh.load(path, force="mesh")
        assert len(mesh.vertices) > 0
    elif suffix in (".mp4", ".mkv", ".mov", ".webm"):
        import imageio_ffmpeg

        assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] > 0
    elif suffix == ".toml":
        tomllib.loads(path.read_text(encoding="utf-8"))
    elif suffix == ".csv":
        import numpy as np

        np.loadtxt(path, delimiter=",", comments="#", skiprows=1, ndmin=2)
    else:
        assert path.stat().st_size > 0


# ------------------------------------------------------------------------ comparing


def _unit(token: str) -> float:
    """One unit of the last digit a printed number shows (0 for an integer)."""
    m = re.fullmatch(r"[-+]?(\d*)(?:\.(\d*))?(?:[eE]([-+]?\d+))?", token)
    assert m is not None, token
    decimals = len(m.group(2) or "")
    exponent = int(m.group(3) or 0)
    if m.group(2) is None and m.group(3) is None:
        return 0.0
    return 10.0 ** (exponent - decimals)


_NUM_GROUP = r"([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)"


def _pattern(want: str) -> tuple[re.Pattern, list[str]]:
    """A README line as a regex, and the numbers it captures: numbers captured, ``...``
    inside a line (a shortened cell) matching any text (a number cut by it is matched
    literally, as a prefix), runs of spaces matching runs of spaces (column widths follow
    the numbers), everything else literal."""
    parts, numbers = [], []
    pieces = " ".join(want.split()).split(ELISION)
    for k, piece in enumerate(pieces):
        if k:
            parts.append(".*?")
        piece = piece.lstrip() if k else piece          # "a ... b": spaces part of "..."
        piece = piece.rstrip() if k < len(pieces) - 1 else piece
        pos = 0
        for m in _NUMBER.finditer(piece):
            parts.append(re.escape(piece[pos:m.start()]).replace(r"\ ", r"\s+"))
            cut = (k and m.start() == 0) or (k < len(pieces) - 1 and m.end() == len(piece))
            if cut:
                parts.append(re.escape(m.group()))
            else:
                parts.append(_NUM_GROUP)
                numbers.append(m.group())
            pos = m.end()
        parts.append(re.escape(piece[pos:]).replace(r"\ ", r"\s+"))
    return re.compile("".join(parts)), numbers


#: Lines whose numbers come out of an iterative optimiser, compared at a relative
#: tolerance instead of the last digit: the chromaticity route's spectrum recovery
#: (colour-science's Meng 2015, scipy's minimiser: its stopping point differs between
#: machines in the 4th digit). {line pattern: relative tolerance}
OPTIMISER_LINES = {re.compile(r"chromaticity route \(|CIEDE2000 = "): 1e-2}


_RULE = re.compile(r"-{3,}")


def line_matches(want: str, got: str) -> bool:
    """Token by token: words exactly, numbers to the README's printed digits; a table's
    rule (a run of 3 or more ``-``) matches a rule of any width."""
    want, got = _RULE.sub("---", want), _RULE.sub("---", got)
    pattern, numbers = _pattern(want)
    m = pattern.fullmatch(" ".join(got.split()))
    if m is None:
        return False
    rel = max([r for pat, r in OPTIMISER_LINES.items() if pat.search(want)], default=0.0)
    for w, g in zip(numbers, m.groups()):
        tol = max(_unit(w), _unit(g), rel * abs(float(w)))
        if tol == 0.0:
            if int(w) != int(g):
                return False
        elif not abs(float(w) - float(g)) <= tol * (1 + 1e-9):
            return False
    return True


def text_matches(shown: list[str], got: list[str]) -> bool:
    """Lines match in order; a ``...`` line absorbs any number of real lines."""
    memo: dict[tuple[int, int], bool] = {}

    def m(i: int, j: int) -> bool:
        if (i, j) in memo:
            return memo[(i, j)]
        if i == len(shown):
            ok = j == len(got)
        elif shown[i].strip() == ELISION:
            ok = any(m(i + 1, k) for k in range(j, len(got) + 1))
        else:
            ok = j < len(got) and line_matches(shown[i], got[j]) and m(i + 1, j + 1)
        memo[(i, j)] = ok
        return ok

    return m(0, 0)


def _elided_json(shown: list[str]) -> str:
    """The README's JSON with ``...`` (an array shown in part) removed, as valid JSON."""
    return re.sub(r",\s*\n\s*\.\.\.\s*\n", "\n", "\n".join(shown) + "\n")


def json_mismatches(want, got, path="$") -> list[str]:
    """Where the README's JSON differs from the real one (empty when it matches)."""
    if isinstance(want, dict):
        if not isinstance(got, dict):
            return [f"{path}: README shows an object, got {type(got).__name__}"]
        out = []
        if set(want) != set(got):
            out.append(f"{path}: keys only in README {sorted(set(want) - set(got))}, "
                       f"only in output {sorted(set(got) - set(want))}")
        for k in want.keys() & got.keys():
            out += json_mismatches(want[k], got[k], f"{path}.{k}")
        return out
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) < len(want):
            return [f"{path}: README shows {len(want)} items, got {got!r:.80}"]
        return [e for k, w in enumerate(want) for e in json_mismatches(w, got[k], f"{path}[{k}]")]
    if isinstance(want, float) and isinstance(got, (int, float)) and not isinstance(got, bool):
        r = repr(want)
        tol = max(_unit(r) if _NUMBER.fullmatch(r) else 0.0, abs(want) * 10.0 ** (1 - JSON_DIGITS))
        return [] if abs(got - want) <= tol * (1 + 1e-9) else [f"{path}: README {want!r}, got {got!r}"]
    return [] if want == got and type(want) is type(got) else [f"{path}: README {want!r}, got {got!r}"]


def is_json(shown: list[str]) -> bool:
    return bool(shown) and shown[0].strip() in ("{", "[")


def mismatch(cmd: Command, ran: Ran) -> str | None:
    """None when the real output matches what the README shows; else a readable diff."""
    if ran.exception is not None:
        return f"raised {type(ran.exception).__name__}: {ran.exception}\n{ran.output}"
    shows_error = any(line.startswith("Error:") for line in cmd.shown)
    if shows_error != (ran.exit_code != 0):
        return f"exit status {ran.exit_code} (README {'shows' if shows_error else 'shows no'} error)"
    got = ran.output.rstrip("\n").split("\n") if ran.output.strip() else []
    shown = cmd.shown[:]
    while shown and not shown[-1].strip():
        shown.pop()
    if is_json(shown):
        try:
            want = json.loads(_elided_json(shown))
            real = json.loads(ran.stdout)
        except json.JSONDecodeError as exc:
            return f"not JSON ({exc})\n--- real output ---\n{ran.output}"
        errs = json_mismatches(want, real)
        return None if not errs else "\n".join(errs[:20])
    if text_matches(shown, got):
        return None
    return ("--- README shows ---\n" + "\n".join(shown) + "\n--- real output ---\n" + "\n".join(got))


# ------------------------------------------------- reduced checks for slow commands

#: ``validate`` runs every check (about 1.5 min on 2 cores: too slow for the suite, and
#: tests/test_validation.py already runs each check function with its tolerance). The
#: test runs the README's ``validate`` command with ``--only`` these fast checks and
#: compares the header, their rows and the ``wrote`` line with the README; the other
#: rows and the ``N checks: ...`` count are not compared. ``--update`` runs it in full.
VALIDATE_FAST_CHECKS = ("jerlov_kd_tables", "iop_relations", "fresnel_identities",
                        "schlick_error", "refractive_index", "whitecap_coverage")
_COUNT_LINE = re.compile(r"^(\d+ checks?: |by kind: )")


def reduced(cmd: Command) -> Command:
    """The command the test runs for CMD, with the shown lines it is compared with."""
    if cmd.argv[:1] != ["validate"] or any(a.startswith("--only") or a in ("--list", "--json")
                                            for a in cmd.argv):
        return cmd
    keep = [s for k, s in enumerate(cmd.shown)
            if k < 2 or not s.strip() or s.startswith("wrote ")
            or (s.split() and s.split()[0] in VALIDATE_FAST_CHECKS)]
    return Command(text=cmd.text, argv=[*cmd.argv, "--only", ",".join(VALIDATE_FAST_CHECKS)],
                   redirect=cmd.redirect, shown=keep, first_line=cmd.first_line,
                   end_line=cmd.end_line)


def drop_count_line(ran: Ran) -> Ran:
    """RAN without the ``N checks: ...`` and ``by kind: ...`` lines (a reduced run counts
    fewer checks)."""
    text = "\n".join(x for x in ran.output.split("\n") if not _COUNT_LINE.match(x))
    return Ran(text, ran.stdout, ran.exit_code, ran.exception)


# --------------------------------------------------------------------- the test


def run_block(block: Block, directory: Path) -> list[tuple[Command, Ran]]:
    """Run a block's commands in order in DIRECTORY."""
    old = Path.cwd()
    os.chdir(directory)
    try:
        return [(cmd, run(cmd)) for cmd in block.commands]
    finally:
        os.chdir(old)


def block_failures(block: Block, directory: Path) -> list[str]:
    """Why a block's real output differs from the README's (the test's reduced checks)."""
    failures = []
    todo = Block(start=block.start, commands=[reduced(c) for c in block.commands])
    for cmd, ran in run_block(todo, directory):
        label = f"$ {cmd.text}"
        if cmd not in block.commands:
            ran = drop_count_line(ran)
            label += f"\n(reduced check, run as: marineopt {shlex.join(cmd.argv)})"
        why = mismatch(cmd, ran)
        if why:
            failures.append(f"{label}\n{why}")
        if ran.exit_code == 0:
            for f in output_files(cmd):
                if f == "-":  # stdout: compared above as printed output
                    continue
                why = check_file(str(directory / f))
                if why:
                    failures.append(f"$ {cmd.text}\n{why}")
    return failures


def pytest_generate_tests(metafunc):
    """One case per README block, its id the block's first command."""
    if "block" in metafunc.fixturenames:
        blocks = parse(README.read_text(encoding="utf-8"))
        metafunc.parametrize("block", blocks, ids=[b.id for b in blocks])


def test_readme_block_runs_as_written(block, tmp_path):
    """Regression: each README command block prints what the README shows (our output)."""
    failures = block_failures(block, tmp_path)
    assert not failures, (
        f"README block at line {block.start + 1} differs from the real output "
        "(regenerate with `.venv/bin/python tests/test_readme.py --update` if the change "
        "is intended):\n\n" + "\n\n".join(failures))


def test_readme_has_the_command_blocks():
    """The parser finds the README's commands (a broken fence would hide them silently)."""
    blocks = parse(README.read_text(encoding="utf-8"))
    commands = [c.argv[0] for b in blocks for c in b.commands]
    assert len(commands) >= 20
    for name in ("spectrum", "foam", "fresnel", "params", "surface", "mesh", "sky", "sun",
                 "render", "presets", "validate"):
        assert name in commands, name


# ------------------------------------------------------------ speed numbers: one source

#: Speeds and times as the README quotes them: "6.48 s", "11.29 M/s", "1.7-1.8x".
_SPEED_UNITS = r"(?:s|M/s|M (?:primary )?rays/s|x)"
_SPEED = re.compile(r"(?<![\w.-])(\d+(?:\.\d+)?(?:-\d+(?:\.\d+)?)?)\s?" + _SPEED_UNITS + r"(?![\w/])")


def speed_numbers(text: str) -> list[str]:
    """Every speed figure in the README's prose (outside command blocks, and outside the
    sections that a benchmark's ``--record`` run writes itself from the same measurements
    as RESULTS.md, e.g. ``accuracy_presets``: those are one source by construction)."""
    prose = re.sub(r"```.*?```", "", text, flags=re.S)
    prose = re.sub(r"<!-- section: accuracy_presets -->.*?<!-- end: accuracy_presets -->", "",
                   prose, flags=re.S)
    return [m.group(0) for m in _SPEED.finditer(prose)]


def test_readme_speed_numbers_come_from_results():
    """Every speed figure in the README appears, as printed, in benchmarks/RESULTS.md."""
    results = (README.parent / "benchmarks" / "RESULTS.md").read_text(encoding="utf-8")
    figures = speed_numbers(README.read_text(encoding="utf-8"))
    assert figures, "no speed figures found: is the pattern still right?"
    missing = [f for f in figures
               if not re.search(r"(?<![\d.])" + re.escape(_SPEED.match(f).group(1)) + r"(?![\d])",
                                results)]
    assert not missing, f"README speed figures not in benchmarks/RESULTS.md: {missing}"


def test_results_render_section_has_one_frame_intersection_ratio():
    """RESULTS.md's render section judges the 10x target on the table's own balanced ratio
    (one definition: frame [s] / intersection per frame [s] of the same run)."""
    results = (README.parent / "benchmarks" / "RESULTS.md").read_text(encoding="utf-8")
    section = results.split("<!-- section: render -->")[1].split("<!-- end: render -->")[0]
    row = next(line for line in section.splitlines() if line.startswith("| balanced |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    frame_s, intersect_s, table_ratio = float(cells[4]), float(cells[5]), cells[7]
    # the printed ratio is frame/intersection of that row (to the rounding of its inputs)
    assert abs(float(table_ratio) - frame_s / intersect_s) <= 0.05 + frame_s * 0.01 / intersect_s**2
    target = re.search(r"within 10x the intersection time: (\d+\.\d)x", section)
    assert target is not None and target.group(1) == table_ratio, (target, table_ratio)
    assert "1920x1080" in section


# ------------------------------------------------------------------ update tool


def _format_json(value, elide: dict, path="$", indent=0) -> list[str]:
    """``json.dumps(indent=2)`` lines, arrays in ELIDE cut to their shown length + ``...``."""
    pad = "  " * indent
    if isinstance(value, dict) and value:
        lines = ["{"]
        items = list(value.items())
        for k, (key, v) in enumerate(items):
            sub = _format_json(v, elide, f"{path}.{key}", indent + 1)
            sub[0] = f"{pad}  {json.dumps(key)}: {sub[0]}"
            if k < len(items) - 1:
                sub[-1] += ","
            lines += sub
        return lines + [pad + "}"]
    if isinstance(value, list) and value:
        keep = elide.get(path)
        shown = value[:keep] if keep is not None and keep < len(value) else value
        lines = ["["]
        for k, v in enumerate(shown):
            sub = _format_json(v, elide, f"{path}[{k}]", indent + 1)
            sub[0] = pad + "  " + sub[0]
            if k < len(shown) - 1 or shown is not value:
                sub[-1] += ","
            lines += sub
        if shown is not value:
            lines.append(pad + "  " + ELISION)
        return lines + [pad + "]"]
    return [json.dumps(value, allow_nan=False)]


def _elisions(shown: list[str]) -> dict:
    """{JSON path of an array: items shown} for each array the README cuts with ``...``."""
    out: dict = {}
    stack: list = []   # (path, count) of open containers
    key_re = re.compile(r'^\s*"((?:[^"\\]|\\.)*)":\s*(.*)$')
    for line in shown:
        s = line.strip()
        m = key_re.match(s)
        rest = m.group(2) if m else s
        parent = stack[-1][0] if stack else "$"
        if stack and isinstance(stack[-1][1], int) and s not in ("]", "],", ELISION):
            here = f"{parent}[{stack[-1][1]}]"
        else:
            here = f"{parent}.{json.loads(chr(34) + m.group(1) + chr(34))}" if m else parent
        if s == ELISION:
            out[stack[-1][0]] = stack[-1][1]
            continue
        if rest.startswith("{") and not rest.rstrip(",").endswith("}"):
            stack.append((here if stack else "$", None))
        elif rest.startswith("[") and not rest.rstrip(",").endswith("]"):
            stack.append((here if stack else "$", 0))
        elif rest.rstrip(",") in ("}", "]"):
            stack.pop()
            if stack and isinstance(stack[-1][1], int):
                stack[-1] = (stack[-1][0], stack[-1][1] + 1)
        elif stack and isinstance(stack[-1][1], int):
            stack[-1] = (stack[-1][0], stack[-1][1] + 1)
    return out


def _strip_key(line: str) -> str:
    """A line's words without its numbers (to find an elided segment's anchor)."""
    return " ".join(_NUMBER.sub("#", line).split())


def _keep_matching(old: list[str], new: list[str]) -> list[str]:
    """NEW, but where the README's line at the same place still matches, that line (so
    its hand shortening, a cell ending in ``...``, survives)."""
    if len(old) != len(new):
        return new
    return [o if line_matches(o, n) else n for o, n in zip(old, new)]


def regenerate(shown: list[str], ran: Ran) -> list[str]:
    """The real output in the README's form: its elisions (``...``) kept."""
    trailing = []
    while shown and not shown[-1].strip():
        trailing.append(shown.pop())
    if is_json(shown):
        real = json.loads(ran.stdout)
        return _format_json(real, _elisions(shown)) + trailing
    got = [g.rstrip() for g in ran.output.rstrip("\n").split("\n")] if ran.output.strip() else []
    if ELISION not in [s.strip() for s in shown]:
        return _keep_matching(shown, got) + trailing
    # segments between elisions: the first is the head of the real output, the last its
    # tail; a middle one is found by its first line's words (numbers aside)
    segments, cur = [], []
    for s in shown:
        if s.strip() == ELISION:
            segments.append(cur)
            cur = []
        else:
            cur.append(s)
    segments.append(cur)
    out = _keep_matching(segments[0], got[: len(segments[0])])
    pos = len(segments[0])
    tail_start = len(got) - len(segments[-1])
    for seg in segments[1:-1]:
        out.append(ELISION)
        if not seg:
            continue
        anchor = _strip_key(seg[0])
        k = next((k for k in range(pos, tail_start) if _strip_key(got[k]) == anchor), None)
        if k is None:
            raise ValueError(f"cannot place the elided segment starting {seg[0]!r}")
        out += _keep_matching(seg, got[k: k + len(seg)])
        pos = k + len(seg)
    out.append(ELISION)
    out += _keep_matching(segments[-1], got[max(tail_start, pos):])
    return out + trailing


def _selected(blocks: list[Block], only: str | None) -> list[Block]:
    return [b for b in blocks if only is None or only in b.id]


def update(readme: Path = README, only: str | None = None) -> int:
    """Rewrite README's shown outputs from the real ones (elisions kept). Returns changes."""
    import tempfile

    text = readme.read_text(encoding="utf-8")
    lines = text.split("\n")
    edits = []
    for block in _selected(parse(text), only):
        with tempfile.TemporaryDirectory() as tmp:
            for cmd, ran in run_block(block, Path(tmp)):
                if ran.exception is not None:
                    raise SystemExit(f"$ {cmd.text}: raised {ran.exception!r}; not updating")
                if mismatch(cmd, ran) is None:
                    continue
                new = regenerate(cmd.shown[:], ran)
                edits.append((cmd.first_line, cmd.end_line, new))
                print(f"updated: $ {cmd.text}", file=sys.stderr)
    for start, end, new in sorted(edits, reverse=True):
        lines[start:end] = new
    if edits:
        tmp_path = readme.with_suffix(".md.tmp")
        tmp_path.write_text("\n".join(lines), encoding="utf-8")
        tmp_path.replace(readme)
    return len(edits)


def check(only: str | None = None) -> int:
    """Run every block as the test does; print the failures. Returns their count."""
    import tempfile

    n = 0
    for block in _selected(parse(README.read_text(encoding="utf-8")), only):
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            fails = block_failures(block, Path(tmp))
        print(("FAIL " if fails else "ok   ") + f"{time.perf_counter() - t0:6.1f} s  {block.id}")
        for f in fails:
            print("    " + f.replace("\n", "\n    "))
        n += bool(fails)
    return n


if __name__ == "__main__":
    import argparse

    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
    ap = argparse.ArgumentParser(description="Run or regenerate the README's command blocks.")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--update", action="store_true",
                   help="rewrite the outputs shown in README.md from the real ones")
    g.add_argument("--check", action="store_true", help="run every block and report")
    ap.add_argument("--only", metavar="TEXT",
                    help="only the blocks whose first command contains TEXT")
    a = ap.parse_args()
    if a.update:
        print(f"{update(only=a.only)} outputs rewritten in {README}", file=sys.stderr)
    sys.exit(check(a.only))
