name: x
duration_s: -1
faults: [{t_s: 1e308, kind: nope}]
people: [{track: [[0, 0], [1]]}]
