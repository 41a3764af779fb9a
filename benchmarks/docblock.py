"""Rewrite one marked table of docs/performance.md (``<!-- name:begin -->`` ...
``<!-- name:end -->``): the benchmarks' one writer of their results."""

from __future__ import annotations

from pathlib import Path


def write_block(
    path: Path, lines: list[str], begin: str, end: str, *, before: str | None = None, head: str = ""
) -> None:
    """Replace the block between ``begin`` and ``end`` (both in ``lines``) in ``path``; a
    file without it gets it before the heading ``before`` (with ``head``), else at the end.
    """
    text = path.read_text() if path.exists() else "# Performance\n"
    block = "\n".join(lines)
    if begin in text and end in text:
        text = text[: text.index(begin)] + block + text[text.index(end) + len(end) :]
    elif before is not None and before in text:
        k = text.index(before)
        text = text[:k] + head + block + "\n\n" + text[k:]
    else:
        text = text.rstrip() + "\n\n" + head + block + "\n"
    path.write_text(text)
    print(f"wrote {path}")
