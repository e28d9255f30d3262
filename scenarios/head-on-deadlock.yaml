# Head-on in a corridor with no room to pass: no rule can let them by. Under the
# priority rule each vehicle waits for the cell the other holds; the protocol stays
# safe and the deadlock monitor reports one cycle, open at the end (metrics.json:
# deadlocks.detected 1, open_at_end 1). Under the inheritance rule (the default) the
# higher one pushes the other back to its end and then waits at the far cell.
name: head-on-deadlock
map: ../networks/corridor-6.map
seed: 1
duration_s: 120
protocol: {tie_break: priority}
vehicles:
  - {name: east, start: [0, 0], destinations: [[5, 0]]}
  - {name: west, start: [5, 0], destinations: [[0, 0]]}
