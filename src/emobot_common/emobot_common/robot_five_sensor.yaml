# The five-ranger robot of the paper's real-valued simulation (paper §6.2, Fig. 7): three
# distance sensors at the front, two at the rear; it moves forward and turns. The paper gives
# no body, drive or sensor figures for it, so it is the EMOBOT robot's body, drive and light
# sensors (robot.yaml) with five of its rangers' kind (docs/sim.md, "Robot descriptions").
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
  # 5 Sharp-style rangers, as the EMOBOT robot's. Index order counter-clockwise from the front centre.
  min_range: 0.10
  max_range: 0.80
  beam_width: 0.07
  rays_per_beam: 3
  noise_std: 0.01
  sensors:
    - {x: 0.225, y: 0.000, heading: 0}      # front centre
    - {x: 0.225, y: 0.120, heading: 30}     # front left
    - {x: -0.225, y: 0.120, heading: 180}   # rear left
    - {x: -0.225, y: -0.120, heading: 180}  # rear right
    - {x: 0.225, y: -0.120, heading: -30}   # front right
light:
  right:   {x: 0.0, y: -0.175, heading: -90}   # sees the food lights in the walls
  ceiling: {x: 0.0, y: 0.0}                    # looks up, sees the lit home spot
