"""Model predictive control: the multiple-shooting OCP (Eq. 6) and its solvers."""
