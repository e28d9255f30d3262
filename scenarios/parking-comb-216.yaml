# A large comb lot: 216 bays (parking/comb-216.map: twelve two-way dead-end aisles
# off a two-way road, entry at its west end, exit at its east end) and an hour of
# Poisson demand, 600 an hour; each vehicle parks for an exponentially distributed
# time (mean 15 minutes), then leaves by the exit. The run lasts an hour and a half.
name: parking-comb-216
map: ../parking/comb-216.map
seed: 1
duration_s: 5400
parking:
  search: gradient
  rate_per_h: 600
  duration_s: 3600       # arrivals in the first hour
  dwell: exp:900
  entry_choice: uniform
  exit_choice: any
protocol:
  tie_break: inherit      # priority inheritance and backtracking, with bay booking (README)
