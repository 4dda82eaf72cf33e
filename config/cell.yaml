# The cell's limits and behaviour. The limits that protect people and the arm are required:
# brickkit refuses to run without them rather than guess.
safety:
  grasp_force_n: 20          # squeeze on a brick, N (the Franka Hand allows up to 70 N)
  max_tcp_speed: 1.7         # m/s at full speed (the Panda's Cartesian limit)
  cobot_tcp_speed: 0.25      # m/s with --speed cobot
  clearance_z: 0.20          # m above the table: every move between bricks and bin crosses here
  hazard_height: 0.07        # m: anything taller than this on the table that perception does
                             # not know (a person's arm) pauses the robot until it has gone
  hazard_min_area: 0.0025    # m^2 of such an object before it counts
grasp:
  speed: 0.2                 # m/s finger speed while grasping
  epsilon_inner: 0.005       # m
  epsilon_outer: 0.005       # m
  max_attempts: 3            # per brick, before giving up on it
behaviour:
  strategy: leftmost         # leftmost (the course project's rule) or nearest
  wait_s: 8                  # how long to wait for a person to add bricks before giving up
  bin_capacity: 24
  min_score: 0.3             # detections scoring below this are not picked
  # After the link to the arm or hand drops (a network loss, no reply): how many times to open a
  # new session, 2 s apart, before stopping with exit 3. Once back, the arm first looks for a
  # person in the cell, then rises straight up and finishes the pick it was on. Left out: 0,
  # never move again on its own after a lost link.
  reconnect_attempts: 2
  # The brick sizes on this cell's table (1x2, 2x2, 1x4, 2x3, 2x4, 2x6). Leave it out when any
  # may come: every brick that two smaller ones could make is then pushed at one half before it
  # is picked. In simulation the scene's sizes are used.
  # stock: [2x4, 2x2]
