"""A :class:`~hshc.review.changes.Review` as Markdown (for a pull-request comment) or text.

Pure functions of the review: the same review gives byte-identical text (specs sorted by
name, witnesses in shortlex order, no timestamps), so a CI job can update one comment in
place.  Markdown starts with the marker :data:`COMMENT_MARKER` for that purpose.
"""

from __future__ import annotations

from collections.abc import Callable

from hshc.des import Automaton

from .changes import (
    SPEC_VERDICTS,
    ComponentReview,
    Difference,
    ObservationChange,
    Review,
    SpecMove,
    SpecReview,
    SpecSide,
    VerdictChange,
    Witness,
)

__all__ = ["COMMENT_MARKER", "format_review", "review_markdown", "review_text"]

#: First line of every Markdown review: lets a CI job find and update its own comment.
COMMENT_MARKER = "<!-- hshc-review -->"

_KINDS = (
    ("allowed", "Allowed now, forbidden before"),
    ("forbidden", "Forbidden now, allowed before"),
    ("completes", "Completes a task now (marked), not before"),
    ("no_longer_completes", "No longer completes a task (marked)"),
)


def _yn(v: bool | None) -> str:
    return {True: "yes", False: "no", None: "n/a"}[v]


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def _size(a: Automaton | None) -> str:
    if a is None:
        return "-"
    return f"{_plural(a.n_states, 'state')}, {_plural(a.n_transitions, 'transition')}"


def _states(a: Automaton | None) -> str:
    return "-" if a is None else str(a.n_states)


def _string(w: Witness) -> str:
    return " ".join(w) if w else "(empty string)"


def _verdict(v: VerdictChange, arrow: str) -> str:
    text = f"{v.label} {_yn(v.before)} {arrow} {_yn(v.after)}"
    return text + (" (regression)" if v.is_regression else "")


def _side_sup(s: SpecSide | None) -> Automaton | None:
    return None if s is None else s.supervisor


def _verdict_cells(s: SpecReview, arrow: str) -> list[str]:
    """Verdict changes; for an added or removed spec, its verdicts that are false."""
    if s.status in ("added", "removed"):
        return [
            f"{v.label} no" + (" (regression)" if v.is_regression else "")
            for v in s.verdicts
            if v.after is False or v.before is False
        ]
    return [_verdict(v, arrow) for v in s.verdicts]


def _one_side(s: SpecReview) -> SpecSide | None:
    """The side that exists, for an added or removed spec."""
    return s.head if s.status == "added" else s.base if s.status == "removed" else None


def _either(s: SpecReview) -> SpecSide:
    """The head side of a spec, or its base side when the head removed it."""
    side = s.head or s.base
    if side is None:  # a SpecReview has at least one side (review.changes.compare)
        raise ValueError(f"spec {s.name!r} is in neither version")
    return side


def _side_lines(s: SpecReview, arrow: str) -> list[str]:
    """Spec, supervisor, policy and verdict lines of one spec section (no bullets)."""
    b, h, one = s.base, s.head, _one_side(s)
    if one is not None:
        out = [f"spec: {_size(one.spec)}"]
        if one.supervisor is not None:
            out.append(f"supervisor: {_size(one.supervisor)} ({one.used})")
        names = dict((k, lab) for k, lab, _ in SPEC_VERDICTS)
        out.append(
            "verdicts: " + ", ".join(f"{names[k]} {_yn(v)}" for k, v in one.verdicts.items())
        )
        return out
    assert b is not None and h is not None
    out = [
        f"spec: {_size(b.spec)} {arrow} {_size(h.spec)}, "
        + ("language changed" if s.spec_changed else "same language")
    ]
    if b.supervisor is not None or h.supervisor is not None:
        out.append(
            f"supervisor: {_size(b.supervisor)} ({b.used}) {arrow} {_size(h.supervisor)} ({h.used})"
        )
    if b.policies != h.policies:
        out.append(
            f"policies: {', '.join(b.policies) or '-'} {arrow} {', '.join(h.policies) or '-'}"
        )
    return out + [_verdict(v, arrow) for v in s.verdicts]


def _witness_lists(d: Difference, k: int, item: Callable[[Witness], str]) -> list[str]:
    """One block per witness kind: a title line, then the witnesses (or 'none')."""
    lines = []
    for attr, title in _KINDS:
        ws = getattr(d, attr)
        if attr in ("completes", "no_longer_completes") and not ws:
            continue  # the closed-language lists always show; the marked ones when non-empty
        more = f" (shortest {k})" if len(ws) == k else ""
        lines.append(f"{title}{more}:" if ws else f"{title}: none")
        lines += [item(w) for w in ws]
    return lines


def _move_line(m: SpecMove) -> str:
    """``Buffer was renamed Store (same language)`` / ``... split into A and B (...)``."""
    if m.kind == "renamed":
        return f"{m.removed} was renamed {m.added[0]} (same language)"
    how = (
        "together the same language"
        if m.same_language
        else "together a different language: see their behaviour below"
    )
    return f"{m.removed} was split into {' and '.join(m.added)} ({how})"


def _status(r: Review, s: SpecReview) -> str:
    """The status of a spec as shown: a rename or split instead of removed/added."""
    m = r.move_of(s.name)
    if m is None:
        return s.status
    if m.kind == "renamed":
        return f"renamed to {m.added[0]}" if s.name == m.removed else f"renamed from {m.removed}"
    return f"split into {', '.join(m.added)}" if s.name == m.removed else f"split from {m.removed}"


def _conflict_lines(r: Review, code: str = "") -> list[str]:
    """The head's blocking witness (and minimal conflicting set) of a new conflict."""
    c = r.new_conflict
    if c is None:
        return []
    w, culprits = c
    out = [
        f"shortest witness of the conflict (after it no marked state can be reached): "
        f"{code}{_string(w)}{code}"
    ]
    if culprits:
        out.append(
            "conflicting specifications (a minimal set: without any one of them the rest "
            f"are nonconflicting): {', '.join(culprits)}"
        )
    return out


# ------------------------------------------------------------------ markdown
def _md_header(r: Review) -> list[str]:
    out = [
        COMMENT_MARKER,
        f"## hshc review: `{r.head.system.name}`",
        "",
        f"Base `{r.base.label}` (`{r.base.source}`) → head `{r.head.label}` (`{r.head.source}`).",
        "",
    ]
    if r.regressions:
        out += ["> [!CAUTION]", "> **A verdict regressed** (exit code 1):"]
        for x in r.regressions:
            out.append(f"> - {x.replace('->', '→')}")
            if x.startswith("nonconflicting:"):
                out += [f">   - {line}" for line in _conflict_lines(r, "`")]
    else:
        out.append("No verdict regressed.")
    out.append("")
    if r.behaviour.changed:
        out.append(
            "**The supervised team's behaviour changed** (its closed or marked language differs)."
        )
    else:
        out.append(
            "**No behaviour change**: the supervised team has the same closed and marked language."
        )
    return [*out, ""]


def _md_summary(r: Review) -> list[str]:
    changed = r.changed_specs
    if not changed:
        return [f"No specification changed ({len(r.specs)} compared).", ""]
    out = [
        "| Spec | Policies | Status | Spec states | Supervisor states | Verdict changes "
        "| Behaviour change |",
        "|---|---|---|---|---|---|---|",
    ]
    for s in changed:
        verdicts = "<br>".join(_verdict_cells(s, "→")) or "—"
        spec = (
            f"{_states(s.base.spec if s.base else None)} → "
            f"{_states(s.head.spec if s.head else None)}"
        )
        sup = f"{_states(_side_sup(s.base))} → {_states(_side_sup(s.head))}"
        out.append(
            f"| {s.name} | {', '.join(s.policies) or '—'} | {_status(r, s)} | {spec} | "
            f"{sup} | {verdicts} | {_yn(s.behaviour.changed)} |"
        )
    unchanged = [s.name for s in r.specs if s.status == "unchanged"]
    if unchanged:
        out += ["", f"Unchanged: {', '.join(unchanged)}."]
    if r.moves:
        out += ["", *(f"Recognised: {_move_line(m)}." for m in r.moves)]
    return [*out, ""]


def _md_witnesses(d: Difference, k: int) -> list[str]:
    out = []
    for line in _witness_lists(d, k, lambda w: f"- `{_string(w)}`"):
        out += [line] if line.startswith("- ") else ["", f"**{line}**"]
    return out


def _plant_size(size: tuple[int, int] | None) -> str:
    if size is None:
        return "-"
    return f"{_plural(size[0], 'state')}, {_plural(size[1], 'transition')}"


def _ctrl(v: bool | None) -> str:
    return {True: "controllable", False: "uncontrollable", None: "-"}[v]


def _component_lines(c: ComponentReview, arrow: str) -> list[str]:
    """Size and controllability lines of one changed component (no bullets)."""
    if c.status in ("added", "removed"):
        return [f"{c.status}: {_size(c.head if c.head is not None else c.base)}"]
    out = [
        f"{_size(c.base)} {arrow} {_size(c.head)}"
        + ("" if c.behaviour.changed else ", same language")
    ]
    assert c.base is not None and c.head is not None
    gone = sorted(c.base.event_set - c.head.event_set)
    new = sorted(c.head.event_set - c.base.event_set)
    if gone or new:
        out.append("events: " + ", ".join([*(f"+{e}" for e in new), *(f"-{e}" for e in gone)]))
    out += [f"{e}: {_ctrl(x)} {arrow} {_ctrl(y)}" for e, x, y in c.controllability]
    out += [f"{e}: {_obs(x)} {arrow} {_obs(y)}" for e, x, y in c.observability]
    return out


def _obs(v: bool) -> str:
    return "observable" if v else "unobservable"


def _observation_lines(c: ObservationChange, arrow: str) -> list[str]:
    """What one robot hears, before and after (no bullets)."""
    out = []
    if c.declared != (True, True):
        word = {True: "declared", False: "what it needs (not declared)"}
        out.append(f"observation: {word[c.declared[0]]} {arrow} {word[c.declared[1]]}")
    if c.gained:
        out.append("now hears: " + ", ".join(f"{e} ({link})" for e, link in c.gained))
    if c.lost:
        out.append("no longer hears: " + ", ".join(f"{e} ({link})" for e, link in c.lost))
    out += [f"{e}: over {x} {arrow} over {y}" for e, x, y in c.relinked]
    return out


def _md_observation(r: Review) -> list[str]:
    if not r.observation:
        return []
    out = ["### Observation (what each robot hears from the others)", ""]
    for c in r.observation:
        out += [f"- `{c.robot}`: {line}" for line in _observation_lines(c, "→")]
    return [*out, ""]


def _md_components(r: Review) -> list[str]:
    out: list[str] = []
    for c in r.changed_components:
        out += [f"### Plant component `{c.name}`: {c.status}", ""]
        out += [f"- {line}" for line in _component_lines(c, "→")]
        if c.status == "changed" and c.behaviour.changed:
            out += _md_witnesses(c.behaviour, r.k)
        out.append("")
    return out


def _md_team(r: Review) -> list[str]:
    b, h = r.base, r.head
    rows = [
        ("plant", _plant_size(b.result.plant_size), _plant_size(h.result.plant_size)),
        ("plant components", str(len(b.result.components)), str(len(h.result.components))),
        ("supervised system", _size(b.supervised), _size(h.supervised)),
        ("centralized supervisor", _size(b.result.centralized), _size(h.result.centralized)),
        ("nonconflicting", _yn(b.result.nonconflicting), _yn(h.result.nonconflicting)),
        (
            "modular = centralized",
            _yn(b.result.modular_equals_centralized),
            _yn(h.result.modular_equals_centralized),
        ),
    ]
    out = ["### Supervised team", "", "| | base | head |", "|---|---|---|"]
    out += [f"| {a} | {x} | {y} |" for a, x, y in rows]
    if r.behaviour.changed:
        out += _md_witnesses(r.behaviour, r.k)
    return [*out, ""]


def _policy_texts(r: Review) -> dict[str, str]:
    """Policy id -> text, the head's wording first."""
    return {**r.base.system.policies, **r.head.system.policies}


def _md_spec(s: SpecReview, k: int, texts: dict[str, str], status: str) -> list[str]:
    pol = f" ({', '.join(s.policies)})" if s.policies else ""
    out = [f"### {s.name}{pol}: {status}", ""]
    out += [f"- {p}: {texts[p]}" for p in s.policies if texts.get(p)]
    out += [f"- {line}" for line in _side_lines(s, "→")]
    plant = ", ".join(_either(s).plant)
    if s.behaviour.changed:
        out.append(
            f"- behaviour with its local plant ({plant}) changed"
            + (" (without the spec: the plant unrestricted)" if _one_side(s) is not None else "")
        )
        out += _md_witnesses(s.behaviour, k)
    else:
        out.append(f"- no behaviour change with its local plant ({plant})")
    return [*out, ""]


def review_markdown(review: Review) -> str:
    """The review as a GitHub-flavoured Markdown pull-request comment.

    Parameters
    ----------
    review : Review

    Returns
    -------
    str
        Header with the regressions and the overall verdict, a summary table of the
        changed specs, the team's sizes, verdicts and witnesses, and one section per
        changed spec.  Witnesses are inline code, events separated by spaces.

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.model import load_system
    >>> from hshc.review import compare, version
    >>> f = Path(__file__).resolve().parents[2] / "models/factory/factory.yaml"
    >>> v = version(load_system(f), "base", "factory.yaml")
    >>> print(review_markdown(compare(v, v)))
    <!-- hshc-review -->
    ## hshc review: `factory`
    <BLANKLINE>
    Base `base` (`factory.yaml`) → head `base` (`factory.yaml`).
    <BLANKLINE>
    No verdict regressed.
    <BLANKLINE>
    **No behaviour change**: the supervised team has the same closed and marked language.
    <BLANKLINE>
    No specification changed (1 compared).
    ...
    """
    out = _md_header(review) + _md_summary(review) + _md_team(review)
    out += _md_components(review)
    out += _md_observation(review)
    texts = _policy_texts(review)
    for s in review.changed_specs:
        out += _md_spec(s, review.k, texts, _status(review, s))
    return "\n".join(out).rstrip("\n") + "\n"


# ------------------------------------------------------------------ text
def _txt_witnesses(d: Difference, k: int, indent: str) -> list[str]:
    return [f"{indent}{line}" for line in _witness_lists(d, k, lambda w: f"    {_string(w)}")]


def _txt_spec(s: SpecReview, k: int, texts: dict[str, str], status: str) -> list[str]:
    pol = f" [{', '.join(s.policies)}]" if s.policies else ""
    out = [f"{s.name}{pol}: {status}, behaviour change: {_yn(s.behaviour.changed)}"]
    out += [f"  {p}: {texts[p]}" for p in s.policies if texts.get(p)]
    out += [f"  {line}" for line in _side_lines(s, "->")]
    if s.behaviour.changed:
        plant = ", ".join(_either(s).plant)
        out.append(f"  with its local plant ({plant}):")
        out += _txt_witnesses(s.behaviour, k, "    ")
    return out


def review_text(review: Review) -> str:
    """The review as plain text for a terminal: the same content as :func:`review_markdown`.

    Parameters
    ----------
    review : Review

    Examples
    --------
    >>> from pathlib import Path
    >>> from hshc.model import load_system
    >>> from hshc.review import compare, version
    >>> f = Path(__file__).resolve().parents[2] / "models/factory/factory.yaml"
    >>> v = version(load_system(f), "base", "factory.yaml")
    >>> print(review_text(compare(v, v)))
    hshc review: factory
    base base (factory.yaml) -> head base (factory.yaml)
    no verdict regressed
    no behaviour change: the supervised team has the same closed and marked language
    ...
    """
    r, b, h = review, review.base, review.head
    out = [
        f"hshc review: {h.system.name}",
        f"base {b.label} ({b.source}) -> head {h.label} ({h.source})",
    ]
    if r.regressions:
        out.append("VERDICT REGRESSED (exit code 1):")
        for x in r.regressions:
            out.append(f"  {x}")
            if x.startswith("nonconflicting:"):
                out += [f"    {line}" for line in _conflict_lines(r)]
    else:
        out.append("no verdict regressed")
    out.append(
        "behaviour of the supervised team changed"
        if r.behaviour.changed
        else "no behaviour change: the supervised team has the same closed and marked language"
    )
    out += [
        "",
        "team: base -> head",
        f"  plant: {_plant_size(b.result.plant_size)} -> {_plant_size(h.result.plant_size)}",
        f"  supervised system: {_size(b.supervised)} -> {_size(h.supervised)}",
        f"  centralized supervisor: {_size(b.result.centralized)} -> {_size(h.result.centralized)}",
        f"  nonconflicting: {_yn(b.result.nonconflicting)} -> {_yn(h.result.nonconflicting)}",
        f"  modular = centralized: {_yn(b.result.modular_equals_centralized)} -> "
        f"{_yn(h.result.modular_equals_centralized)}",
    ]
    if r.behaviour.changed:
        out += _txt_witnesses(r.behaviour, r.k, "  ")
    out.append("")
    comps = r.changed_components
    if comps:
        out.append(f"plant components: {len(comps)} of {len(r.components)} changed")
        for c in comps:
            out.append(f"{c.name}: {c.status}")
            out += [f"  {line}" for line in _component_lines(c, "->")]
            if c.status == "changed" and c.behaviour.changed:
                out += _txt_witnesses(c.behaviour, r.k, "  ")
        out.append("")
    if r.observation:
        out.append(f"observation: {len(r.observation)} robots hear otherwise")
        for oc in r.observation:
            out += [f"  {oc.robot}: {line}" for line in _observation_lines(oc, "->")]
        out.append("")
    changed = r.changed_specs
    out.append(f"specs: {len(changed)} of {len(r.specs)} changed")
    out += [f"  recognised: {_move_line(m)}" for m in r.moves]
    texts = _policy_texts(r)
    for s in changed:
        out += _txt_spec(s, r.k, texts, _status(r, s))
    unchanged = [s.name for s in r.specs if s.status == "unchanged"]
    if unchanged:
        out.append(f"unchanged: {', '.join(unchanged)}")
    return "\n".join(out) + "\n"


def format_review(review: Review, fmt: str = "markdown") -> str:
    """:func:`review_markdown` (``fmt="markdown"``) or :func:`review_text` (``"text"``).

    Parameters
    ----------
    review : Review
    fmt : str, optional

    Raises
    ------
    ValueError
        For any other format.

    Examples
    --------
    >>> format_review(None, "html")  # doctest: +IGNORE_EXCEPTION_DETAIL
    Traceback (most recent call last):
    ValueError: unknown format 'html'
    """
    if fmt == "markdown":
        return review_markdown(review)
    if fmt == "text":
        return review_text(review)
    raise ValueError(f"unknown format {fmt!r}: expected markdown or text")
