"""Synthesis workflows (monolithic, modular Algorithm 1), reports and output files.

Sits above :mod:`hshc.des` and :mod:`hshc.model`: takes plant components and bound
specifications, runs the engine, and turns the result into TCT-style text, JSON and
supervisor files.  :func:`load_automaton_file` reads ``.gen``, ``.ads`` and YAML.
"""

from .io import load_automaton_file, write_files
from .report import output_files, report_text, synthesis_json
from .workflow import (
    SpecInput,
    SpecResult,
    SynthesisError,
    SynthesisResult,
    modular,
    monolithic,
    quick,
    spec_name,
    supervisor_name,
    verified_supervisors,
)

__all__ = [
    "SpecInput",
    "SpecResult",
    "SynthesisError",
    "SynthesisResult",
    "load_automaton_file",
    "modular",
    "monolithic",
    "output_files",
    "quick",
    "report_text",
    "spec_name",
    "supervisor_name",
    "synthesis_json",
    "verified_supervisors",
    "write_files",
]
