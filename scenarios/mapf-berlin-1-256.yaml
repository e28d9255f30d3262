# A 256x256 floor: movingai's Berlin_1_256 (47,540 cells) with 50 agents from the
# benchmark's random-1 .scen. Full tables would take some 28 GB (every cell a route
# to every cell); `destinations: used` routes to the 50 goals only (docs/routing.md,
# "Destination-restricted tables"), a few hundred MB.
name: mapf-berlin-1-256
map: ../networks/Berlin_1_256.map
seed: 1
backend: grid
duration_s: 3600
protocol: {tie_break: inherit}
routing: {destinations: used}
scen: {file: ../networks/Berlin_1_256-random-1.scen, agents: 50}
