# Calibration of the EMOBOT board's sensors and encoders (docs/driver.md, "Calibration").
# The driver reads this file at start-up (parameter calibration_file; empty = this file).
# Replace the numbers with those measured on your robot; the structure is checked on load.

infrared:
  # Sharp GP2Y0A21YK0F (the successor of the GP2D12, same 10-80 cm range and curve shape).
  # The board samples the analog output with a 10-bit ADC against a 5.0 V reference.
  adc_bits: 10
  adc_vref: 5.0
  # Typical output voltage against distance to a white reflector (90 % reflectance), read off
  # Fig. "Example of distance measuring characteristics (output)" of the Sharp GP2Y0A21YK0F data
  # sheet (Sharp, sheet E4-A00201EN). Values are by eye from the printed curve (about +-0.05 V);
  # single sensors vary by +-10 %: calibrate each robot. Distance in metres, strictly increasing;
  # voltage strictly decreasing. The curve peaks near 0.06 m and falls again closer than that,
  # which is why the paper keeps the robot more than 10 cm from obstacles.
  curve:
    - {distance: 0.10, volts: 2.30}
    - {distance: 0.15, volts: 1.65}
    - {distance: 0.20, volts: 1.30}
    - {distance: 0.25, volts: 1.08}
    - {distance: 0.30, volts: 0.93}
    - {distance: 0.40, volts: 0.74}
    - {distance: 0.50, volts: 0.61}
    - {distance: 0.60, volts: 0.52}
    - {distance: 0.70, volts: 0.46}
    - {distance: 0.80, volts: 0.41}

light:
  # lux = gain * raw + offset for each ambient light sensor (the board sends 16-bit counts).
  right: {gain: 1.0, offset: 0.0}
  ceiling: {gain: 1.0, offset: 0.0}

encoders:
  # Encoder counts per metre of track travel (motor encoder x gearbox / wheel circumference).
  counts_per_metre: 2000.0
  # Skid steer: the wheels slip sideways when turning, so the track width that turns
  # (v_r - v_l) / W into the real yaw rate is wider than the geometric one of robot.yaml.
  # effective W = track_width_factor * drive.track_width. 1.0 = ideal differential drive.
  track_width_factor: 1.0
