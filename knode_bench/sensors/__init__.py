"""Sensors between the plant and the controller: motion-capture emulation."""
