# Multi-robot path finding on movingai room-32-32-4 (rooms joined by one-cell
# doors): 20 agents from the benchmark's random-1 .scen, single-step reservation.
name: mapf-room-32-32-4
map: ../networks/room-32-32-4.map
seed: 1
duration_s: 1800
protocol: {reservation: single}
scen: {file: ../networks/room-32-32-4-random-1.scen, agents: 20}
