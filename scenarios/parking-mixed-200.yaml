# The main job's demand on a mixed lot: 202 bays (parking/mixed-200.map: the
# skeleton of parking/lot-200.map, two entries and two exits, two-way aisles
# between the one-way cross-aisles of the one-way lot) and half an hour of Poisson
# arrivals, 720 an hour, at either entry; each vehicle parks for an exponentially
# distributed time (mean 20 minutes), then leaves by the exit nearest to its bay.
# The run lasts an hour.
name: parking-mixed-200
map: ../parking/mixed-200.map
seed: 1
duration_s: 3600
parking:
  search: gradient
  rate_per_h: 720
  duration_s: 1800       # arrivals in the first half hour
  dwell: exp:1200
  entry_choice: uniform
  exit_choice: any
protocol:
  tie_break: inherit      # priority inheritance and backtracking, with bay booking (README)
