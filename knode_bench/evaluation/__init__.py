"""Rollouts (closed loop, open loop) and metrics as pure functions."""
