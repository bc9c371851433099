"""Capture the ``--help`` of every command into ``docs/_report/help/*.txt``.

``commands.md`` includes these files, so the usage it shows is the parsers' own at build
time. Each command is run through its public ``main`` with ``--help``.
"""

import contextlib
import io
from pathlib import Path

COMMANDS = {
    "gbs-theory": ("gbs_theory.cli", []),
    "gbs-theory-describe": ("gbs_theory.cli", ["describe"]),
    "gbs-theory-report": ("gbs_theory.cli", ["report"]),
    "gbs-theory-figures": ("gbs_theory.cli", ["figures"]),
    "proofs-check": ("proofs_check.cli", []),
    "proofs-check-replay": ("proofs_check.cli", ["replay"]),
}


def _help(module, args):
    import importlib

    main = importlib.import_module(module).main
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
        main(args + ["--help"])
    return out.getvalue()


def capture(app):
    folder = Path(app.srcdir) / "_report" / "help"
    folder.mkdir(parents=True, exist_ok=True)
    for name, (module, args) in COMMANDS.items():
        text = _help(module, args)
        path = folder / f"{name}.txt"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


def setup(app):
    app.connect("builder-inited", capture)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
