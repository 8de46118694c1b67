# The demo tour with a guide the camera cannot foresee (issue 19): the planned path walked
# with seeded speed changes (±30 %) and three pauses of 2 s, filmed by the receding-horizon
# camera (planner: receding), which predicts the guide 5 steps ahead from what it has seen.
name: factory-unknown-guide
model: ../models/factory.wrl
time_step: 0.1
layout: {floor: auto, cell: 0.1, walk_band: [0.10, 2.0], sight_band: [1.25, 1.75]}
guide:
  radius: 0.3
  height: 1.75
  speed: 1.5
  acceleration: 0.8
  turning_radius: 0.5
  turn_rate: 90
  start: {position: [0, 21], heading: 90}
  perturb: {seed: 3, speed: 0.3, every: 4, pauses: 3, pause: 2}
  stops:
    - {position: [0, 19], dwell: 2, label: "Entrance", face: [0, 0]}
    - {position: [-15, 13], dwell: 3, label: "CNC machining", face: [-15, 8.8]}
    - {position: [-14, -8.65], dwell: 3, label: "Rack aisle", face: [-20, -8.65]}
    - {position: [17, -11.5], dwell: 3, label: "Robot cells", face: [17, -16.5]}
    - {position: [12, 6], dwell: 3, label: "Press line", face: [12, 9.8]}
    - {position: [20, 11.5], dwell: 3, label: "Office corner", face: [21, 12.5]}
camera:
  height: 1.7
  look_at_height: 1.3
  distance: {min: 1.0, neutral: 3.0, max: 6.0}
  angle: {range: 110, step: 3}
  window: 5
planner: receding
render: {size: [1280, 720], fps: 30, samples: 4}
