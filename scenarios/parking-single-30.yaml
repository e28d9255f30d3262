# A small lot behind one gate: 30 bays (parking/single-30.map: three two-way
# dead-end aisles off a two-way road whose west end is the one cell that is both
# entry and exit), so that vehicles coming in and going out share it. An hour of
# Poisson demand, 100 an hour; each vehicle parks for an exponentially distributed
# time (mean 15 minutes), then leaves through the gate. The run lasts an hour and
# a half.
name: parking-single-30
map: ../parking/single-30.map
seed: 1
duration_s: 5400
parking:
  search: gradient
  rate_per_h: 100
  duration_s: 3600       # arrivals in the first hour
  dwell: exp:900
  entry_choice: uniform
  exit_choice: any
protocol:
  tie_break: inherit      # priority inheritance and backtracking, with bay booking (README)
