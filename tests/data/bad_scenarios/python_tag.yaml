# Tags that construct objects are refused.
name: bad
start: {x: 0.0, y: 5.0, theta: 0.0}
goal: {x: 10.0, y: 5.0}
description: !!python/object/apply:os.system ['true']
