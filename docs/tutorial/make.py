"""Write the tutorial's two other forms from docs/tutorial/tutorial.py (the source):
the notebook docs/tutorial/tutorial.ipynb (jupytext) and the site's page
docs/tutorial.md.  Run after editing the script:

    python docs/tutorial/make.py

tests/test_tutorial.py fails when either is out of date, and executes the notebook.
"""

from __future__ import annotations

import re
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPT = HERE / "tutorial.py"
NOTEBOOK = HERE / "tutorial.ipynb"
PAGE = HERE.parent / "tutorial.md"


def cells(text: str) -> list[tuple[str, str]]:
    """(kind, source) of each cell of a percent-format script, header left out."""
    text = re.sub(r"\A# ---\n.*?# ---\n", "", text, flags=re.S)
    out = []
    for chunk in re.split(r"^# %%", text, flags=re.M)[1:]:
        head, _, body = chunk.partition("\n")
        if "[markdown]" in head:
            lines = [ln[2:] if ln.startswith("# ") else ln.lstrip("#") for ln in body.splitlines()]
            out.append(("markdown", "\n".join(lines).strip()))
        else:
            out.append(("code", body.strip()))
    return out


def page(text: str) -> str:
    """The tutorial as a Markdown page: markdown cells as they are, code in fences."""
    parts = [
        "<!-- generated from docs/tutorial/tutorial.py by docs/tutorial/make.py; do not edit -->"
    ]
    for kind, src in cells(text):
        parts.append(src if kind == "markdown" else f"```python\n{src}\n```")
    return "\n\n".join(parts) + "\n"


def notebook_text(text: str) -> str:
    """The paired notebook (unexecuted), as jupytext writes it."""
    import jupytext

    return jupytext.writes(jupytext.reads(text, fmt="py:percent"), fmt="ipynb")


def main() -> None:
    text = SCRIPT.read_text(encoding="utf-8")
    PAGE.write_text(page(text), encoding="utf-8")
    NOTEBOOK.write_text(notebook_text(text), encoding="utf-8")
    print(f"wrote {PAGE} and {NOTEBOOK}")


if __name__ == "__main__":
    main()
