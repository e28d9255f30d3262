# The paper's automated-parking demo (§VI-B-2) on its 4x4 lot: ten vehicles arrive
# at the entry (1,3) six seconds apart, the cells guide each to a vacant bay (the
# gradient of the cells' distance to the nearest vacant bay; `park: greedy` for the
# paper's rule), it parks for 60-150 s, then leaves by the exit (2,3). Eight bays:
# the last two find the lot full and leave unserved (or wait outside while the
# cells know no vacant bay).
name: parking-demo-4x4
map: ../parking/demo-4x4.map
seed: 1
duration_s: 900
vehicles:
  - {start: [1, 3], enter_s: 1, park: gradient, dwell_s: 60, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 7, park: gradient, dwell_s: 70, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 13, park: gradient, dwell_s: 80, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 19, park: gradient, dwell_s: 90, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 25, park: gradient, dwell_s: 100, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 31, park: gradient, dwell_s: 110, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 37, park: gradient, dwell_s: 120, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 43, park: gradient, dwell_s: 130, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 49, park: gradient, dwell_s: 140, destinations: [[2, 3]], order: one, leave: true}
  - {start: [1, 3], enter_s: 55, park: gradient, dwell_s: 150, destinations: [[2, 3]], order: one, leave: true}
