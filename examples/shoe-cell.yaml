# A shoe-manufacturing cell, after the paper's evaluation: the arm picks an upper from the
# conveyor, holds it under the roughing laser, presses it on the gluing machine, and returns
# to the conveyor. Fast motion (the moves between machines) is ~20 % of the cycle.
# Units: metres, seconds, degrees (theta). See docs/scenario.md.
name: shoe-cell

workspace:            # the floor area the tracker covers, m: 10 m x 10 m around the base, so
  x: [-3.0, 7.0]      # that every policy's range (arm reach 1.4 m + up to 1.5 x the proximity
  y: [-3.5, 6.5]      # sensor's 2.3 m) lies inside the tracker's view

grid:
  dx: 0.05            # m, cell side
  dt: 0.33            # s, tracker period and model step

stop_time: 1.0        # s, the robot brakes to rest within T_stop once a halt acts
decision_latency: 0.1 # s, from a tracker sample to the halt command acting on the drives
braking:              # speed along the path while braking (fractions of T_stop and of speed)
  profile: [[0, 1], [1, 0]]   # linear deceleration
prediction:
  # go_commitment: a GO lets the robot run until the next decision acts (dt + latency =
  # 0.43 s) and then brake for T_stop: m = ceil(1.43 / 0.33) = 5 steps. plan: the paper's
  # question, the full-speed plan over ceil(T_stop / dt) = 4 steps.
  question: go_commitment

human:
  radius: 0.25        # m, a standing person seen from above

thresholds:
  impact: robot_speed      # an impact is a contact with a link point faster than robot_speed
  robot_speed: 0.25        # m/s: a slower (or stopped) robot at the contact is not an impact
  relative_speed: 0.25     # m/s: the paper's rule (impact: relative_speed) and the relspeed atom
  halt_probability: 0.05   # halt when P(impact within m steps) reaches this

occupancy:
  swept: true         # a cell is occupied if the link covers it at any time of a step

robot:
  base: [2.0, 1.5]    # m, the revolute base joint
  link_width: 0.12    # m
  reach: [0.3, 1.4]   # m, limits of the prismatic joint rho
  limits:
    theta: {speed: 90, accel: 180}   # deg/s, deg/s^2
    rho: {speed: 0.5, accel: 1.0}    # m/s, m/s^2

task:
  stations:                          # theta in degrees from +x, rho in m
    conveyor:  {theta: 180, rho: 1.2}
    laser_in:  {theta: 90,  rho: 1.0}
    laser_out: {theta: 110, rho: 1.0}
    glue:      {theta: 0,   rho: 1.1}
  start: conveyor
  speed_classes:                     # scale factors on the joint limits
    slow: {speed: 0.25, accel: 0.25}
    fast: {speed: 1.0, accel: 1.0}
  cycle:                             # ~28.6 s; fast moves 5.7 s, the roughing pass 1.4 s
    - dwell: pick
      duration: [3, 5]               # s, uniform
    - move: laser_in
      speed: fast
    - dwell: laser warm-up
      duration: [4, 6]
    - move: laser_out
      name: roughing pass
    - move: glue
      speed: fast
    - dwell: glue press
      duration: [10, 15]
    - move: conveyor
      speed: fast
