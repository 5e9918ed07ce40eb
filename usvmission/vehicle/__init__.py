"""
Talking to a vehicle.

``protocol`` (the mission protocol as a pure state machine), ``link`` (the pymavlink
connection), ``mavsdk_backend`` (the only MAVSDK user), ``transfer`` (upload, download, read-back),
``verify`` (item-by-item comparison), ``preflight`` (checks before sending, vehicle limits), ``operations``
(start, monitor), ``router`` (the ground-station bridge; with ``link`` the only pymavlink users outside ``sim``).
May import ``mission``, ``errors``, ``geo``; position watches come in as plain callables.
"""
