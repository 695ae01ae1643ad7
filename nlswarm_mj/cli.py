"""The ``nlswarm`` command line: one program, thin subcommands over the library.

Every user mistake (bad text, unknown agent type, missing checkpoint, no EGL) ends as one line
on stderr and exit code 2; set ``NLSWARM_DEBUG=1`` to see the traceback instead.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

EXIT_USER_ERROR = 2


class UserError(ValueError):
    """A mistake the user can fix; printed as one line, never as a traceback."""


def write_json(path: str | os.PathLike[str], payload: dict[str, Any]) -> None:
    """Write ``payload`` as JSON atomically (temp file, then rename), so no half-written file is left."""
    target = Path(path)
    if target.exists() and target.is_dir():
        raise UserError(f"--json {str(path)!r} is a folder; give a file path")
    if not target.parent.exists():
        raise UserError(f"--json {str(path)!r}: folder {str(target.parent)!r} does not exist")
    tmp = target.with_name(f".{target.name}.tmp")
    tmp.write_text(json.dumps(payload, indent=2, sort_keys=True) + "\n")
    os.replace(tmp, target)


def _cmd_parse(args: argparse.Namespace) -> int:
    import nlp

    command = nlp.parse(args.text, backend=args.backend)
    print(json.dumps(command.as_dict()))
    if args.json:
        write_json(args.json, {"text": args.text, "backend": args.backend, "command": command.as_dict()})
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with all subcommands (exposed for the docs and tests)."""
    parser = argparse.ArgumentParser(prog="nlswarm", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="subcommand", required=True, metavar="SUBCOMMAND")

    p = sub.add_parser("parse", help="text -> Command JSON")
    p.add_argument("text")
    p.add_argument("--backend", default="hdc", help="parser backend: hdc (default, embedded) or llm")
    p.add_argument("--json", metavar="PATH", help="also write the result as JSON")
    p.set_defaults(func=_cmd_parse)

    for register in _REGISTRARS:
        register(sub)
    return parser


_REGISTRARS: list = []


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``nlswarm`` program."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, RuntimeError) as exc:  # user-facing errors are these
        if os.environ.get("NLSWARM_DEBUG"):
            raise
        print(f"nlswarm {args.subcommand}: error: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print(f"nlswarm {args.subcommand}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
