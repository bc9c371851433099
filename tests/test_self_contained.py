"""The repository explains itself: no file points to notes outside it.

Every citation of the theory goes to the project's own pages under ``docs/theory/``; a
clone has nothing else, so a reference to a sibling folder or to a notes file that is not
in the repository is a broken link for every reader.
"""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# A parent folder's "shared" notes, or a bare theory.md (the project's pages are docs/theory/*.md).
OUTSIDE = re.compile(r"\.\./shared|\bshared/(theory|domains|paper|style)|(?<![\w/-])theory\.md")


def _tracked_files():
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.fail(f"git ls-files failed in {ROOT}: {out.stderr.strip()}")
    return [ROOT / name for name in out.stdout.split("\0") if name]


def outside_references(paths, root=ROOT):
    """``(path relative to root, line number, line)`` of every line that points outside the repository."""
    found = []
    for path in paths:
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, FileNotFoundError, IsADirectoryError):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if OUTSIDE.search(line):
                found.append((path.relative_to(root).as_posix(), number, line.strip()))
    return found


def test_the_pattern_catches_every_spelling(tmp_path):
    notes = "/".join(("..", "shared"))  # spelt in pieces, so this file does not itself point outside
    lines = [f"see {notes}/theory.md", "as in `theory.md` section 4", f"({notes[3:]}/domains.md)",
             "docs/theory/claims.md is ours", "theory_md = 1", "the theory pages"]
    f = tmp_path / "x.py"
    f.write_text("\n".join(lines))
    assert [n for _, n, _ in outside_references([f], root=tmp_path)] == [1, 2, 3]


def test_no_tracked_file_points_outside_the_repository():
    files = [p for p in _tracked_files() if p.resolve() != Path(__file__).resolve()]
    assert len(files) > 50
    bad = outside_references(files)
    assert not bad, "references outside the repository:\n" + "\n".join(f"{p}:{n}: {line}" for p, n, line in bad)


def test_the_theory_pages_exist():
    for page in ("setting", "algorithms", "statements", "claims"):
        assert (ROOT / "docs" / "theory" / f"{page}.md").is_file(), page
