# A dynamic environment as in the paper's §V: every second each may-fail cell
# without a vehicle fails with probability p, a failed cell recovers with q. A
# robot makes three round trips s -> g. Set `controller: self_nav` for the
# paper's self-navigation baseline: with the same seed it sees the same failures.
name: dynamic-round-trips
map: ../networks/dynamic-10x6.map
seed: 1
duration_s: 3600
controller: afada
dynamics: {p: 0.01, q: 0.05, cells: map}
vehicles:
  - {name: robot, start: s, destinations: [g, s, g, s, g, s]}
