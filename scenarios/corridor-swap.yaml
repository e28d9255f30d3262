# Two vehicles swap ends of a corridor that has one side pocket.
name: corridor-swap
map: ../tests/data/pocket-corridor.map
seed: 1
duration_s: 300
vehicles:
  - {name: east, start: [0, 1], destinations: [[6, 1]]}
  - {name: west, start: [6, 1], destinations: [[0, 1]]}
