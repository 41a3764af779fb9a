"""PyBullet execution of supervised heterogeneous teams (paper Sec. 2, 4 and 5).

:mod:`.scenario` (``kind: scenario`` files, strict schema, positioned errors) ->
:mod:`.world` (scene), :mod:`.bodies` (quadrotor, differential drive), :mod:`.sensors`
(lidars), :mod:`.network` (connectivity graph, shared maps) -> :mod:`.runtime`
(supervisors, hybrid robots, executive, monitor; no physics) -> :mod:`.runner` (the
250 Hz / 50 Hz loop) -> :mod:`.outputs` (CSV, JSON, plots, GIF, MP4), :mod:`.recording`
(``run.mcap`` for Foxglove), :mod:`.replay` (``replay.html``);
:func:`hshc.cli.simulate` is the ``hshc simulate`` command.  PyBullet is imported only by the
modules that need it; without it they raise an error that says
``pip install 'hshc[sim]'``.  See ``docs/simulation.md``.
"""

__all__ = ["load_scenario", "simulate", "write_outputs"]


def __getattr__(name: str):
    if name == "load_scenario":
        from hshc.sim.scenario import load_scenario

        return load_scenario
    if name == "simulate":
        from hshc.sim.runner import simulate

        return simulate
    if name == "write_outputs":
        from hshc.sim.outputs.files import write_outputs

        return write_outputs
    raise AttributeError(name)
