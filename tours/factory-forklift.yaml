# The demo tour with a forklift that parks across the main aisle at t = 50 s, while the guide
# walks from the rack aisle to the robot cells (issue 19, online.edits): the guide walks round
# it, the camera re-plans from where it is, the frames show the crate from then on.
name: factory-forklift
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
  stops:
    - {position: [0, 19], dwell: 2, label: "Entrance", face: [0, 0]}
    - {position: [-15, 13], dwell: 3, label: "CNC machining", face: [-15, 8.8]}
    - {position: [-14, -8.65], dwell: 3, label: "Rack aisle", face: [-20, -8.65]}
    - {position: [17, -11.5], dwell: 3, label: "Robot cells", face: [17, -16.5]}
    - {position: [12, 6], dwell: 3, label: "Press line", face: [12, 9.8]}
camera:
  height: 1.7
  look_at_height: 1.3
  distance: {min: 1.0, neutral: 3.0, max: 6.0}
  angle: {range: 110, step: 3}
planner: best-first
online:
  edits:
    - {at: 50, box: [1.0, -9.8, 3.5, -7.6], height: 2.2, label: "forklift"}
render: {size: [1280, 720], fps: 30, samples: 4}
