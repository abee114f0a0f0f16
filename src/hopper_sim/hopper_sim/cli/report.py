"""``hopper report``: regenerate the tables and figures of docs/reproduction.md from the code."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import UserError


def register(sub: argparse._SubParsersAction) -> None:
    from ..report import DOC, FIGURES

    p = sub.add_parser("report", help="regenerate docs/reproduction.md tables and figures (paper defaults)")
    p.add_argument("--doc", metavar="PATH", default=str(DOC), help="the Markdown document with generated blocks")
    p.add_argument("--figures", metavar="DIR", default=str(FIGURES), help="where the PNG figures go")
    p.add_argument("--no-figures", action="store_true", help="only the tables")
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 if the document's tables are stale")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..report import generate_blocks, read_blocks, report_figures, update_document

    doc = Path(args.doc)
    try:
        text = doc.read_text()
    except OSError as exc:
        raise UserError(f"cannot read {doc}: {exc.strerror}") from None
    blocks = generate_blocks()
    if args.check:
        stale = sorted(name for name, body in blocks.items() if read_blocks(text).get(name) != body)
        if stale:
            print(f"hopper report: stale blocks in {doc}: {', '.join(stale)} (run 'hopper report')")
            return 1
        print(f"hopper report: {doc} is current")
        return 0
    try:
        doc.write_text(update_document(text, blocks))
    except ValueError as exc:
        raise UserError(f"{doc}: {exc}") from None
    print(f"hopper report: {len(blocks)} blocks written to {doc}")
    if not args.no_figures:
        for path in report_figures(out=Path(args.figures)):
            print(f"figure: {path} ({path.stat().st_size // 1024} kB)")
    return 0
