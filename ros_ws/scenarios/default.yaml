# satsim scenario "default": the paper-A spacecraft separated from the launcher with body rates
# (4, 4, 2) deg/s (R4/R5 envelope corner), then detumble (B-dot) -> acquisition -> three-axis hold
# of the orbital frame on three 10 A m^2 magnetorquers (issue 4; docs/controller.md), 5 orbits.
# Every disturbance of paper A (1)-(6) on, every Table 2 error drawn uniformly within its bound
# from the seed, white sensor noise on. Tilted IGRF-2020 dipole rotating with the Earth.
# Aerodynamic and solar torques: the physical models (issue 4) in the issue's geometry, a
# sun-synchronous orbit with the ascending node at 10:30 local time (RAAN 337.5 deg at this
# 12:00 UTC equinox epoch: local time 12 h + RAAN / 15 deg/h). The paper's worst case (Table 1
# constant in body axes, node near noon): --set aerodynamic.model=constant
# --set solar.model=constant --set orbit.raan_deg=0.
/**:
  ros__parameters:
    seed: 1
    epoch_utc: "2026-03-20T12:00:00Z"
    earth:
      rotation: true
      rotation_angle_at_epoch_deg: 358.0342   # GMST at the epoch (linear formula, 280.46061837 + 360.98564736629 d)
    orbit:
      mean_motion_deg_s: 0.0612               # paper A sec. 10.2 (r = 7043 km)
      inclination_deg: 98.0                   # A-10
      raan_deg: 337.5                         # ascending node at 10:30 local time (see above)
      argument_of_latitude_deg: 0.0           # A-9: t = 0 at the ascending node
    field:
      model: igrf2020_dipole
    time:
      integration_step_s: 0.1
      control_period_s: 1.0
    run:
      orbits: 5.0
    plant:
      inertia_kg_m2: [14.151, 0.0, 0.0, 0.0, 15.200, 0.0, 0.0, 0.0, 12.454]
      inertia_spread_distribution: uniform    # Table 2 #6
dynamics:
  ros__parameters:
    initial:
      omega_deg_s: [4.0, 4.0, 2.0]
      attitude_frame: orbital
      quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
environment:
  ros__parameters:
    aerodynamic:
      model: physical                         # flow direction in body axes, density model
      spread_distribution: uniform            # Table 2 #7
    solar:
      model: physical                         # cannonball torque following the Sun, eclipses
      spread_distribution: uniform            # Table 2 #8
sensors:
  ros__parameters:
    magnetometer:
      scale_error_distribution: uniform       # Table 2 #5
      noise_std_T: 5.0e-8
    gyro:
      bias_distribution: uniform              # Table 2 #4
      noise_std_deg_s: 1.0e-4
    attitude:
      error_distribution: uniform             # Table 2 #3
      noise_std_deg: 0.01
    orbit_knowledge:
      error_distribution: uniform             # Table 2 #1, #2
controller:
  ros__parameters:
    mode: auto                                # detumble -> acquire -> hold (sat_controller.attitude_controller)
    dipole_limit_Am2: 10.0
    saturation: scale                         # keeps the torque direction
    detumble:
      gain_Am2_s_per_T: 1.0e8
    compensation:
      enabled: true                           # residual + induced dipole of [A, eq. (4)] subtracted
    hold:
      feed_forward: model_preview             # LQR preview of the on-board disturbance prediction (docs/controller.md)
