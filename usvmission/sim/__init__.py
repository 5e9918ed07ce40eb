"""
Simulated vehicles for tests and the demo.

``vehicle`` (a boat that answers as ArduPilot Rover 4.6.2 does), ``boat`` (its kinematics), ``relay`` (a
lossy UDP relay), ``grounding`` (where it floats), ``ardupilot`` (starts a real ArduPilot Rover SITL where
the user has one), ``demo`` (fly a plan end to end). May import ``vehicle``, ``mission``, ``charts``,
``geo``, ``planner`` and pymavlink.
"""
