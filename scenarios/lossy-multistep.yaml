# Six vehicles criss-cross an open 8x8 floor with multi-step reservation while 30%
# of all messages (cell to cell and vehicle to cell) are lost, 10% duplicated and
# delivered up to 50 ms late. Timeouts, new sequence numbers and leases keep every
# vehicle going; nothing collides (the paper lost trials to exactly this).
name: lossy-multistep
map: ../networks/open-8x8.map
seed: 3
duration_s: 900
protocol: {reservation: multi, horizon: 4}
channel: {latency_s: 0.005, jitter_s: 0.05, loss: 0.3, duplication: 0.1}
vehicle_link: {latency_s: 0.005, jitter_s: 0.05, loss: 0.3, duplication: 0.1}
vehicles:
  - {start: [0, 0], destinations: [[7, 7], [0, 0]]}
  - {start: [7, 7], destinations: [[0, 0], [7, 7]]}
  - {start: [0, 7], destinations: [[7, 0], [0, 7]]}
  - {start: [7, 0], destinations: [[0, 7], [7, 0]]}
  - {start: [3, 0], destinations: [[4, 7]]}
  - {start: [4, 7], destinations: [[3, 0]]}
