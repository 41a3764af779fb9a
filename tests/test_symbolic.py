"""The BDD supcon counts (issue 13) against the explicit engine.

Transfer lines TL(N, 2) for N = 2..8 and random plants and specifications (hypothesis,
strategies of tests/strategies.py): same numbers of states and transitions as
:func:`hshc.des.supcon`, including empty supervisors.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from strategies import plant_and_spec

from hshc.des import Automaton, DESError, supcon

pytest.importorskip("dd.cudd")

from hshc.des.symbolic import symbolic_supcon  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from transfer_line import transfer_line  # noqa: E402

EXAMPLES = int(os.environ.get("HSHC_HYPOTHESIS_EXAMPLES", "60"))


@pytest.mark.parametrize("n", [2, 3, 4, 5, 6, 7, 8])
def test_transfer_line_counts(n):
    machines, buffers = transfer_line(n, 2)
    S = supcon(machines, buffers)
    r = symbolic_supcon(machines, buffers)
    assert (r.states, r.transitions) == (S.n_states, S.n_transitions)
    if n >= 3:  # the closed form used beyond explicit memory below
        assert (S.n_states, S.n_transitions) == (2 * 5 ** (n - 1), 16 * (2 * n + 1) * 5 ** (n - 3))


@pytest.mark.parametrize("n", [12, 16, 24])
def test_transfer_lines_beyond_explicit_memory(n):
    """TL(12, 2) (98 M states, 781 M transitions) and TL(16, 2) follow the closed form
    2 * 5^(N-1) states, 16 (2N+1) 5^(N-3) transitions that the explicit engine and
    libFAUDES give for N <= 10 (docs/performance.md); exactly, beyond CUDD's double (N = 24:
    2.4·10^16 states > 2^53)."""
    machines, buffers = transfer_line(n, 2)
    r = symbolic_supcon(machines, buffers)
    assert (r.states, r.transitions) == (2 * 5 ** (n - 1), 16 * (2 * n + 1) * 5 ** (n - 3))


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(plant_and_spec(1, 3, max_states=4, spec_max_states=4))
def test_random_supcon_counts(ps):
    plants, spec = ps
    S = supcon(plants, spec)
    event("empty supervisor" if S.is_empty else "non-empty supervisor")
    r = symbolic_supcon(plants, [spec])
    assert (r.states, r.transitions) == (S.n_states, S.n_transitions)


def test_foreign_spec_event_is_an_error():
    M = Automaton.from_lists("M", ["i"], ["s"], [("i", "s", "i")], "i", ["i"], ["s"])
    K = Automaton.from_lists("K", ["0"], ["zz"], [], "0", ["0"])
    with pytest.raises(DESError, match="'zz' that no plant component has"):
        symbolic_supcon([M], [K])
