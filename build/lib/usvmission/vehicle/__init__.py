"""
Talking to a vehicle.

``protocol`` (the mission protocol as a pure state machine), ``link`` (the only pymavlink user outside
``sim``), ``mavsdk_backend`` (the only MAVSDK user), ``transfer`` (upload, download, read-back),
``verify`` (item-by-item comparison), ``operations`` (start, monitor). May import ``mission``, ``errors``,
``geo``.
"""
