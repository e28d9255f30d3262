# Scale (issue 6, §8): the 1,006-bay lot (parking/lot-1000.map: four entries, four
# exits) and four hours of Poisson demand, 750 vehicles an hour (about 3,000), each
# parking for an exponentially distributed time of mean 75 minutes, so that the
# lot runs above 90% full; each leaves by the exit nearest its bay. The run lasts
# four and a half hours after the warm-up. About 10 s on the grid
# (--backend grid); on SUMO see the README ("Parking lots", scale).
name: parking-lot-1000
map: ../parking/lot-1000.map
seed: 1
duration_s: 16200
parking:
  search: gradient
  rate_per_h: 750
  duration_s: 14400
  dwell: exp:4500
  entry_choice: uniform
  exit_choice: any
