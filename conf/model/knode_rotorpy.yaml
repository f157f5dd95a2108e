# model=knode trained on RotorPy's Crazyflie as shipped (plant=rotorpy: tau_m = 0.072 s)
# whatever the task flies, its training flights flown by the motor-aware nominal MPC
# (data.mpc.motor: first_order): at the shipped lag the 12-state MPC that flies today's
# training data loses the vehicle. The same network, data and recipe as model=knode; the
# data's MPC is in the data spec, so in the model's hash. Its vehicle is RotorPy's file,
# fixed, so that studies sweeping the task's vehicle.motor_tau fly one trained model.
defaults:
  - knode
  - _self_           # (data.vehicle, vehicle: null first, then RotorPy's)
  - /vehicle@data.vehicle: rotorpy_crazyflie
  - /vehicle@vehicle: rotorpy_crazyflie
name: knode_rotorpy
vehicle: null
data:
  # plant=rotorpy's node (conf/plant/rotorpy.yaml), as shipped, whatever the task's plant
  # (a value, not a merge onto the task's plant node: oc.create)
  plant: "${oc.create:{_target_: knode_bench.plants.rotorpy_motors.RotorPyMotorPlant, name: rotorpy, aero: true, sample_dt: 0.002, param_overrides: {}, vehicle_file: crazyflie}}"
  vehicle: null
  mpc:
    motor:
      _target_: knode_bench.control.motor.FirstOrderMotor
display:             # the report's label and colour (no effect on any result)
  label: "KNODE, trained on RotorPy"
  mpc_label: "KNODE-MPC, trained on RotorPy"
  colour: "tab:purple"
  recipe: "variant"
  differs: >-
    model=knode with its training flights on RotorPy's Crazyflie as shipped (tau_m 0.072 s),
    flown by the motor-aware nominal MPC, whatever the task flies
