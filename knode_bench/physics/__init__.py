"""Quadrotor physics written once over an array-ops namespace (numpy | casadi | torch)."""
