"""The route planners of BARN: a route over the known map (:mod:`.plan`) and the
followers ``route-iapf`` and ``route-dwa`` (:mod:`.follow`)."""
