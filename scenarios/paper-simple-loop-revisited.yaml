# The paper's §V task on its simple-loop field as re-read in docs/paper-fields.md
# ("Revisited"): one robot makes
# three round trips s -> g -> s while the map's may-fail cells fail (p, per second,
# when free of vehicles) and recover (q). The paper's two conditions are
# q = 0.05 and q = 0.01. Set `controller: self_nav` for the paper's
# self-navigation baseline: with the same seed it sees the same failures.
name: paper-simple-loop-revisited
map: ../networks/simple-loop-revisited.map
seed: 1
duration_s: 3600
controller: afada
protocol: {tie_break: priority}  # as in the evaluation so far; one robot meets no other
dynamics: {p: 0.01, q: 0.05, cells: map}
vehicles:
  - {name: robot, start: s, destinations: [g, s, g, s, g, s]}
