"""The paper's physical-experiment setup rebuilt in simulation (Sec. IV-A, IV-C, Figs. 6-7).

An MPC on the base station commands 3-D accelerations at the motion-capture rate; on board,
a geometric SE(3) controller and the attitude/thrust loop run at the plant rate. The true
plant is RotorPy's Crazyflie (an independent simulator); the MPC sees motion-capture
poses with noise and latency and velocities estimated from them. Flights are written as
flight logs (``logs.py``), the same schema a real Crazyflie log is read from.
"""
