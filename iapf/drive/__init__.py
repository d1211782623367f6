"""The drive: what stands between the closed loop and a physics engine.

- :mod:`iapf.drive.motor`: the wheel drives (PI driver, DC gearmotor, torque lag);
- :mod:`iapf.drive.rolling`: rolling resistance and the caster, the body's mass model;
- :mod:`iapf.drive.engine`: the fault-safe step every engine's plant inherits;
- :mod:`iapf.drive.timing`: the physics substeps of a control period, and one
  ``physics_loop_vs_raw_step`` measurement;
- :mod:`iapf.drive.loop_bench`: the closed loop timed against bare engine steps.

Pure code (no simulator is imported here): the engine packages :mod:`iapf.physics`
and :mod:`iapf.physics_mujoco` build on it; it builds on :mod:`iapf.sim` and below.
"""
