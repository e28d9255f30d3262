# Head-on in a corridor with no room to pass: each vehicle waits for the cell the
# other holds. The protocol stays safe and the deadlock monitor reports one cycle,
# open at the end (metrics.json: deadlocks.detected 1, open_at_end 1).
name: head-on-deadlock
map: ../networks/corridor-6.map
seed: 1
duration_s: 120
vehicles:
  - {name: east, start: [0, 0], destinations: [[5, 0]]}
  - {name: west, start: [5, 0], destinations: [[0, 0]]}
