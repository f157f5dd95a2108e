# The 12-state MPC: no motor model; its input (the wrench) is held over each step.
_target_: knode_bench.control.motor.no_motor
