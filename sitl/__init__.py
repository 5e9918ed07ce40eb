"""Simulation for usvmission: a simulated ArduPilot-like boat, a lossy UDP relay, an ArduPilot SITL launcher."""
