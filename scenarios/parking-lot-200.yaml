# The main job's lot: 202 bays (parking/lot-200.map: two entries, two exits,
# one-way aisles) and half an hour of demand: Poisson arrivals, 720 an hour, at
# either entry; each vehicle parks for an exponentially distributed time (mean 20
# minutes) in a bay the cells guide it to, then leaves by the exit nearest to its
# bay. The run lasts an hour after the warm-up.
name: parking-lot-200
map: ../parking/lot-200.map
seed: 1
duration_s: 3600
parking:
  search: gradient       # greedy: the paper's rule (an adjacent vacant bay, else on along the aisle)
  rate_per_h: 720
  duration_s: 1800       # arrivals in the first half hour
  dwell: exp:1200
  entry_choice: uniform
  exit_choice: any       # the exit nearest to its bay, found by the cells (or uniform, nearest: to the entry)
