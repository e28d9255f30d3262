# Multi-robot path finding and execution (the paper's §VI-B-1 demo) on the movingai
# benchmark map random-32-32-10: 100 agents from the benchmark's random-1 .scen,
# distinct starts and goals; agents stay at their goals (and step aside when one
# is in another's way). scripts/mapf_table.sh runs 20/50/100 agents, single- and
# multi-step, on this map and room-32-32-4.
name: mapf-random-32-32-10
map: ../networks/random-32-32-10.map
seed: 1
duration_s: 1800
protocol: {reservation: multi, horizon: 4}
scen: {file: ../networks/random-32-32-10-random-1.scen, agents: 100}
