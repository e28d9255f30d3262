# Two vehicles swap the ends of a corridor with one passing bay at (4,0). When they
# meet, the one of lower rank (the higher id, "west") steps aside into the bay and
# waits a little longer than the other can; "east" passes; both arrive.
name: corridor-swap
map: ../networks/passing-bay.map
seed: 1
duration_s: 300
vehicles:
  - {name: east, start: [0, 1], destinations: [[6, 1]]}
  - {name: west, start: [6, 1], destinations: [[0, 1]]}
