"""Writers and readers at the edge of the pipeline.

:mod:`~hshc.export.gen` reads and writes libFAUDES ``.gen`` files,
:mod:`~hshc.export.ads` TCT ``.ADS`` files (and reads pitct's ``.DES``), and
:mod:`~hshc.export.dot` draws an automaton (optionally with a supervisor's disabled
events) as Graphviz DOT text.
"""

from hshc.export.ads import AdsFormatError, read_ads, read_pitct_des, save_ads, write_ads
from hshc.export.dot import (
    DotRenderError,
    DotTimeoutError,
    has_graphviz,
    render,
    render_bytes,
    render_within,
    to_dot,
)
from hshc.export.gen import GenFormatError, read_gen, save_gen, write_gen

__all__ = [
    "AdsFormatError",
    "DotRenderError",
    "DotTimeoutError",
    "GenFormatError",
    "read_ads",
    "read_gen",
    "read_pitct_des",
    "has_graphviz",
    "render",
    "render_bytes",
    "render_within",
    "save_ads",
    "save_gen",
    "to_dot",
    "write_ads",
    "write_gen",
]
