# The demo tour with traffic: tours/factory-demo.yaml's stops through models/factory.wrl (its
# robot arms swing, its conveyors' parts travel: models/README.md), and an AGV towing a cart
# round the main aisle, which the guide crosses twice: it waits for it. Every key is in tours/README.md.
# Positions are world [x, z] in metres on the floor; north is -z. Every key is in tours/README.md.
name: factory-agv
model: ../models/factory.wrl
units: 1.0
up: auto
time_step: 0.1

layout:
  floor: auto
  cell: 0.1
  walk_band: [0.10, 2.0]
  sight_band: [1.25, 1.75]

guide:
  radius: 0.3
  height: 1.75
  speed: 1.5
  acceleration: 0.8
  turning_radius: 0.5
  turn_rate: 90
  start: {position: [0, 21], heading: 90}      # inside the south roller door, facing north
  stops:
    - {position: [0, 19], dwell: 2, label: "Entrance", face: [0, 0]}
    - {position: [-15, 13], dwell: 3, label: "CNC machining", face: [-15, 8.8]}      # between 3 m machines
    - {position: [-14, -8.65], dwell: 3, label: "Rack aisle", face: [-20, -8.65]}    # 6.5 m racks both sides
    - {position: [17, -11.5], dwell: 3, label: "Robot cells", face: [17, -16.5]}      # behind fences
    - {position: [12, 6], dwell: 3, label: "Press line", face: [12, 9.8]}
    - {position: [20, 11.5], dwell: 3, label: "Office corner", face: [21, 12.5]}      # round the corner

camera:
  height: 1.7
  look_at_height: 1.3
  fov: 60
  radius: 0.2
  v_max: 2.0
  distance: {min: 1.0, neutral: 3.0, max: 6.0}
  angle: {range: 110, step: 3}
  start: {distance: 3.0, angle: 0}

preferences:
  - {from: 0, to: 40, l0: 3.0, alpha0: 0, w: [1, 1, 1, 1]}
  - {from: 40, to: 80, l0: 2.5, alpha0: 30, w: [1, 1, 2, 1]}
  - {from: 80, to: 1000, l0: 3.5, alpha0: -20, w: [1, 1, 1, 1]}

planner: best-first

online:
  mode: none
  edits: []

world:
  movers:
    # A tugger 2.5 m long, 1.8 m high, round the main aisle (z -3.25 .. 3.25) anticlockwise
    # seen from above: west along z = 1.5, east along z = -1.5, 102 m at 1 m/s, leaving at
    # 2.4 s: it reaches the guide's first crossing (x -10.7, t 33 s) as the guide does, and the
    # second (x 13.6, t 89 s) just after.
    - label: AGV_1
      shape: {box: [2.5, 1.8, 1.0]}
      path: [[22, 1.5], [-24, 1.5], [-24, -1.5], [24, -1.5], [24, 1.5]]
      speed: 1.0
      loop: true
      start: 2.4
      colour: [0.1, 0.45, 0.85]

render:
  size: [1280, 720]
  fps: 30
  samples: 4
  avatar: builtin
