# The paper's reconfigurable-environment demo (§VI-A): a round trip s -> g -> s.
# g is unreachable at first and the cells tell the vehicle to wait; once (3,1) is
# plugged in, the cells detect the connection and the vehicle goes. While it
# rests at g, (2,0) is added (a new path along the top) and (2,1), on the path it
# used, is removed: the cells re-route and guide it back by the new path.
name: reconfigurable
map: ../networks/reconfigurable.map
seed: 1
duration_s: 300
events:
  - {t_s: 10, add: [3, 1]}
  - {t_s: 40, add: [2, 0]}
  - {t_s: 40, remove: [2, 1]}
vehicles:
  - {name: robot, start: s, destinations: [g, s], dwell_s: 30}
