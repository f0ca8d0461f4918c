# The EMOBOT robot (paper §6.2, Fig. 8; paper-readings §5).
# Coordinates in base_link (REP 103: x forward, y left, z up), metres and degrees;
# base_link is the centre of the footprint on the floor.
body:
  length: 0.45
  width: 0.35
  height: 0.35
  mass: 8.0            # kg (not given in the paper; a plausible value)
drive:
  track_width: 0.30    # distance between the left and right wheel rows
  wheels_per_side: 3
  max_speed: 0.2       # m/s, nominal forward speed
  max_turn_rate: 96.0  # deg/s, nominal turning rate
  max_track_speed: 0.30      # m/s a track can reach (turning needs ±0.25)
  max_track_accel: 1.5       # m/s^2 per track
infrared:
  # 18 Sharp-style rangers. Index order runs counter-clockwise from the front centre.
  min_range: 0.10
  max_range: 0.80
  beam_width: 0.07     # m, the 6-8 cm beam of the paper
  rays_per_beam: 3
  noise_std: 0.01      # m at 0.5 m, growing with the square of the distance
  sensors:
    - {x: 0.225, y: 0.000, heading: 0}
    - {x: 0.225, y: 0.060, heading: 15}
    - {x: 0.225, y: 0.120, heading: 30}
    - {x: 0.210, y: 0.165, heading: 50}
    - {x: 0.120, y: 0.175, heading: 90}
    - {x: 0.000, y: 0.175, heading: 90}
    - {x: -0.120, y: 0.175, heading: 90}
    - {x: -0.210, y: 0.165, heading: 130}
    - {x: -0.225, y: 0.090, heading: 180}
    - {x: -0.225, y: 0.000, heading: 180}
    - {x: -0.225, y: -0.090, heading: 180}
    - {x: -0.210, y: -0.165, heading: -130}
    - {x: -0.120, y: -0.175, heading: -90}
    - {x: 0.000, y: -0.175, heading: -90}
    - {x: 0.120, y: -0.175, heading: -90}
    - {x: 0.210, y: -0.165, heading: -50}
    - {x: 0.225, y: -0.120, heading: -30}
    - {x: 0.225, y: -0.060, heading: -15}
light:
  right:   {x: 0.0, y: -0.175, heading: -90}   # sees the food lights in the walls
  ceiling: {x: 0.0, y: 0.0}                    # looks up, sees the lit home spot
