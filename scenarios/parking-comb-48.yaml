# A comb lot, the commonest surface lot: 48 bays (parking/comb-48.map: four
# two-way dead-end aisles off a two-way road, entry at the road's west end, exit
# at its east end) and an hour of demand: Poisson arrivals, 150 an hour; each
# vehicle parks for an exponentially distributed time (mean 15 minutes) in a bay
# the cells guide it to, then leaves by the exit. The run lasts an hour and a half.
name: parking-comb-48
map: ../parking/comb-48.map
seed: 1
duration_s: 5400
parking:
  search: gradient
  rate_per_h: 150
  duration_s: 3600       # arrivals in the first hour
  dwell: exp:900
  entry_choice: uniform
  exit_choice: any
protocol:
  tie_break: inherit      # priority inheritance and backtracking, with bay booking (README)
