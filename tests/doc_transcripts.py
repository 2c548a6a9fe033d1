"""The docs' headless transcripts ("real output") re-run against the code, and re-made.

A transcript is a ``console`` block in README.md or docs/*.md whose commands are
``rankapp run --headless ...``, each optionally fed by ``printf '...' |`` and filtered by
``| grep WORD``; the lines after a command are its stdout. The commands of one block run
in order in one fresh folder (so a later ``--resume`` finds the session).

    python tests/doc_transcripts.py            # check: which blocks no longer match
    python tests/doc_transcripts.py --update   # re-make them in place

A command with a ``# comment`` and no output shown is run but not compared.
``--update`` keeps what each input line means when the learner's queries change: an id the
old query showed at position k becomes the id the new query shows at position k (ids the
query never showed, such as a deliberate mistake, are kept).
"""

from __future__ import annotations

import json
import math
import os
import re
import shlex
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))
_BLOCK = re.compile(r"^```console\n(.*?)^```", re.S | re.M)
_COMMAND = re.compile(r"^(?:printf '(?P<input>[^']*)' \| )?(?P<cmd>rankapp run --headless[^|]*?)"
                      r"(?: 2>/dev/null)?(?: \| grep (?P<grep>\w+))?(?P<comment>\s+#.*)?$")


@dataclass
class Command:
    """One ``$`` line of a transcript and the stdout lines shown after it."""

    line: str
    args: list[str]
    input: list[str] | None
    grep: str | None
    comment: str
    output: list[str] = field(default_factory=list)

    def render(self) -> str:
        head = "" if self.input is None else \
            "printf '" + "".join(f"{s}\\n" for s in self.input) + "' | "
        cmd = shlex.join(["rankapp", *self.args])
        tail = "" if self.grep is None else f" 2>/dev/null | grep {self.grep}"
        return f"$ {head}{cmd}{tail}{self.comment}"


@dataclass
class Transcript:
    path: Path
    span: tuple[int, int]  # the block's body in the file's text
    commands: list[Command]

    def render(self) -> str:
        return "".join(c.render() + "\n" + "".join(o + "\n" for o in c.output)
                       for c in self.commands)


def parse_block(body: str) -> list[Command] | None:
    """The commands of a console block, or None when it is not a headless transcript."""
    commands: list[Command] = []
    for line in body.splitlines():
        if line.startswith("$ "):
            m = _COMMAND.match(line[2:])
            if m is None:
                return None
            raw = m["input"]
            commands.append(Command(
                line, shlex.split(m["cmd"])[1:],
                None if raw is None else raw.removesuffix("\\n").split("\\n"), m["grep"],
                m["comment"] or ""))
        elif commands:
            commands[-1].output.append(line)
        elif line.strip():
            return None
    return commands or None


def transcripts(paths: tuple[Path, ...] = DOCS) -> list[Transcript]:
    found = []
    for path in paths:
        text = path.read_text(encoding="utf-8")
        for m in _BLOCK.finditer(text):
            commands = parse_block(m[1])
            if commands:
                found.append(Transcript(path, m.span(1), commands))
    return found


def run(commands: list[Command], folder: Path, timeout: float = 120.0) -> list[list[str]]:
    """Each command's stdout lines (grep applied), run in order in ``folder``."""
    env = dict(os.environ, HOME=str(folder), COLUMNS="80", NO_COLOR="1")
    env.pop("RANKAPP_CACHE_KEY", None)
    outputs = []
    for c in commands:
        feed = ({"stdin": subprocess.DEVNULL} if c.input is None
                else {"input": "".join(line + "\n" for line in c.input)})
        done = subprocess.run([sys.executable, "-m", "rankapp", *c.args], capture_output=True,
                              text=True, cwd=folder, env=env, timeout=timeout, **feed)
        lines = done.stdout.splitlines()
        outputs.append([s for s in lines if c.grep is None or c.grep in s])
    return outputs


def same(shown: str, got: str) -> bool:
    """Two JSON lines equal but for float noise (1e-5), or two equal text lines."""
    try:
        a, b = json.loads(shown), json.loads(got)
    except ValueError:
        return shown == got
    return _close(a, b)


def _close(a: object, b: object) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        return (isinstance(a, (int, float)) and isinstance(b, (int, float))
                and math.isclose(a, b, rel_tol=1e-5, abs_tol=1e-5))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def mismatches(t: Transcript, folder: Path) -> list[str]:
    """Where ``t``'s shown output differs from a fresh run's (empty: it matches)."""
    out = []
    for c, got in zip(t.commands, run(t.commands, folder), strict=True):
        if c.comment and not c.output:  # shown for its comment: run, not compared
            continue
        if len(got) != len(c.output) or not all(map(same, c.output, got)):
            out.append(f"{t.path.name}: `{c.line[:70]}...` shows {len(c.output)} lines, "
                       f"a run gives {len(got)}; first difference: "
                       + next((f"{s!r} vs {g!r}" for s, g in zip(c.output, got, strict=False)
                               if not same(s, g)), "(length)"))
    return out


def _queries_answered(output: list[str], n_lines: int) -> list[list[int]]:
    """The items of the query each of ``n_lines`` input lines answered: a reply ends with
    the query shown next (or the summary)."""
    shown: list[list[int]] = []
    for line in output:
        event = json.loads(line)
        if event.get("type") == "query":
            shown.append(list(event["items"]))
    return shown[:n_lines]


def _remap(line: str, old: list[int], new: list[int]) -> str:
    where = {item: k for k, item in enumerate(old)}
    return re.sub(r"\d+", lambda m: str(new[where[int(m[0])]])
                  if int(m[0]) in where and where[int(m[0])] < len(new) else m[0], line)


def update(t: Transcript) -> Transcript:
    """``t`` re-made on the current code, each input id moved to its position's new id."""
    commands = [Command(c.line, c.args, None if c.input is None else list(c.input), c.grep,
                        c.comment, list(c.output)) for c in t.commands]
    for i, c in enumerate(commands):
        if c.input is None or c.grep is not None:
            continue
        old = _queries_answered(c.output, len(c.input))
        for k in range(len(c.input)):
            with tempfile.TemporaryDirectory() as tmp:
                new = _queries_answered(run(commands[: i + 1], Path(tmp))[i], len(c.input))
            if k < len(old) and k < len(new):
                c.input[k] = _remap(c.input[k], old[k], new[k])
    with tempfile.TemporaryDirectory() as tmp:
        for c, got in zip(commands, run(commands, Path(tmp)), strict=True):
            if c.output or not c.comment:
                c.output = got
    return Transcript(t.path, t.span, commands)


def main(argv: list[str]) -> int:
    found = transcripts()
    if "--update" not in argv:
        bad = []
        for t in found:
            with tempfile.TemporaryDirectory() as tmp:
                bad += mismatches(t, Path(tmp))
        print("\n".join(bad) or f"all {len(found)} transcripts match")
        return 1 if bad else 0
    for path in {t.path for t in found}:
        text = path.read_text(encoding="utf-8")
        for t in sorted((t for t in found if t.path == path), key=lambda t: -t.span[0]):
            text = text[: t.span[0]] + update(t).render() + text[t.span[1]:]
        path.write_text(text, encoding="utf-8")
        print(f"updated {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
