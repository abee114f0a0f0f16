"""The document's generated blocks and the Markdown they hold (tables, numbers)."""

from __future__ import annotations

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[4] / "docs" / "reproduction.md"
"""The report in the source tree."""
FIGURES = DOC.parent / "figures"
"""Where the report's figures go."""

BLOCK = re.compile(
    r"(<!-- generated: (?P<name>[\w-]+) -->\n)(?P<body>(?:.*?\n)?)(<!-- /generated: (?P=name) -->)", re.S
)


def read_blocks(text: str) -> dict[str, str]:
    """The body of every generated block, by name (without its last newline)."""
    return {m["name"]: m["body"].removesuffix("\n") for m in BLOCK.finditer(text)}


def update_document(text: str, blocks: dict[str, str]) -> str:
    """``text`` with every generated block replaced; a block the text lacks is an error."""
    missing = set(blocks) - set(read_blocks(text))
    if missing:
        raise ValueError(f"document lacks generated blocks: {', '.join(sorted(missing))}")
    return BLOCK.sub(lambda m: m[1] + blocks.get(m["name"], m["body"].removesuffix("\n")) + "\n" + m[4], text)


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _n(x: float | None, digits: int = 1) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"
