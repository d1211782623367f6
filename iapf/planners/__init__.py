"""The planners beyond the paper, each in its own module or package.

- :mod:`iapf.planners.robust`: ``iapf-robust``, a size-aware field with its side
  choice, its boundary-following escape and the collision shield;
- :mod:`iapf.planners.dwa`: ``dwa``, the dynamic window approach;
- :mod:`iapf.planners.navfn`: ``navfn``, a navigation function on a grid;
- :mod:`iapf.planners.route`: ``route-iapf`` and ``route-dwa``, a route over the known
  map (:mod:`iapf.planners.route.plan`) followed by a local planner
  (:mod:`iapf.planners.route.follow`).

They build on :mod:`iapf.core` only (the paper's maths, the planner protocol and
declarations, the collision shield and the clearance geometry they share).
"""
