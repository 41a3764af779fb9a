"""Supervisors outside the simulator: a supervisor process on a message bus.

:mod:`~hshc.deploy.protocol` holds the process's state (:class:`TeamSupervisor`), its key
layout and JSON messages, without any bus; :mod:`~hshc.deploy.bus` puts it on Eclipse
Zenoh (``hshc serve``) and gives the client the simulator uses as its supervisor bank
(``hshc simulate --bus zenoh``).  Generated code is an export concern
(:mod:`hshc.export.codegen`).
"""

from .protocol import Keys, ProtocolError, TeamSupervisor, decode_event, encode

__all__ = ["Keys", "ProtocolError", "TeamSupervisor", "decode_event", "encode"]
