"""Synthesis workflows (monolithic, modular Algorithm 1), reports and output files.

Sits above :mod:`hshc.des` and :mod:`hshc.model`: takes plant components and bound
specifications, runs the engine, and turns the result into TCT-style text, JSON and
supervisor files.  :func:`synthesize` is the one entry point for a loaded system (every
command calls it); it returns one result type per mode (:class:`ModularResult`,
:class:`SymmetricResult`, :class:`MonolithicResult`).  :func:`quick` is the quick form
(:func:`~hshc.synthesis.io.read_quick_form` reads its files).  :func:`load_automaton_file`
reads ``.gen``, ``.ads`` and YAML.
"""

from .io import load_automaton_file, write_files
from .report import output_files, report_text, synthesis_json
from .results import (
    ModularResult,
    MonolithicResult,
    SpecInput,
    SpecResult,
    SpecVerdict,
    SymmetricResult,
    SynthesisError,
    SynthesisResult,
    spec_name,
    supervisor_name,
)
from .workflow import (
    modular,
    monolithic,
    quick,
    runnable_supervisors,
    synthesize,
    verified_supervisors,
)

__all__ = [
    "ModularResult",
    "MonolithicResult",
    "SpecInput",
    "SpecResult",
    "SpecVerdict",
    "SymmetricResult",
    "SynthesisError",
    "SynthesisResult",
    "load_automaton_file",
    "modular",
    "monolithic",
    "output_files",
    "quick",
    "report_text",
    "runnable_supervisors",
    "spec_name",
    "supervisor_name",
    "synthesis_json",
    "synthesize",
    "verified_supervisors",
    "write_files",
]
