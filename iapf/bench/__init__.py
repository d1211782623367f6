"""The speed measurements behind ``iapf bench``.

- :mod:`iapf.bench.kinematic`: the planner and the ideal loop (one robot, batched robots);
- :mod:`iapf.bench.batch`: the batch layer (process pool speedup, Dask against the pool);
- :mod:`iapf.bench.barn`: a physics run in a BARN world (real-time factors, pass estimates).

The closed loop against bare engine steps is timed by :mod:`iapf.drive.loop_bench`
inside each engine's package (:mod:`iapf.physics.throughput`,
:mod:`iapf.physics_mujoco.throughput`), where the engine itself may be called.
"""
