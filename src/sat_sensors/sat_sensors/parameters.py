"""Parameter schema of the sensors node (Table 2 errors #1-#5 of paper A)."""
from sat_common.parameters import Param, ParameterSchema, length, non_negative
from sat_common.shared_parameters import DISTRIBUTIONS

SENSORS = ParameterSchema("sensors", [
    Param("magnetometer.scale_error_bound", [0.1, 0.1, 0.1],
          "Table 2 #5: relative error of each measured component (constant per run)", "-", length(3)),
    Param("magnetometer.scale_error_distribution", "none", "draw", choices=DISTRIBUTIONS),
    Param("magnetometer.noise_std_T", 0.0, "white noise per sample and axis", "T", non_negative),
    Param("gyro.bias_bound_deg_s", [0.001, 0.001, 0.001], "Table 2 #4: rate error (constant bias)",
          "deg/s", length(3)),
    Param("gyro.bias_distribution", "none", "draw", choices=DISTRIBUTIONS),
    Param("gyro.noise_std_deg_s", 0.0, "white noise per sample and axis", "deg/s", non_negative),
    Param("attitude.error_bound_deg", [0.1, 0.1, 0.1],
          "Table 2 #3: roll, pitch, yaw determination error (constant)", "deg", length(3)),
    Param("attitude.error_distribution", "none", "draw", choices=DISTRIBUTIONS),
    Param("attitude.noise_std_deg", 0.0, "white noise per sample and axis", "deg", non_negative),
    Param("orbit_knowledge.radius_error_bound_m", 5000.0, "Table 2 #1: error of |r| (constant); "
          "a negative bound with the 'max' draw is the signed worst case", "m"),
    Param("orbit_knowledge.inclination_error_bound_deg", 1.0, "Table 2 #2: inclination error "
          "(signed like the radius error)", "deg"),
    Param("orbit_knowledge.error_distribution", "none", "draw", choices=DISTRIBUTIONS),
    Param("orbit_knowledge.model", "table2", "orbit knowledge: the truth with the Table 2 #1/#2 "
          "errors (table2, the papers'), or the on-board TLE propagated with SGP4, independent of "
          "the truth (sgp4; its error is published on /sensors/orbit_error)",
          choices=("table2", "sgp4")),
    Param("orbit_knowledge.tle_line1", "", "sgp4: on-board TLE line 1 (empty: orbit.tle_line1)"),
    Param("orbit_knowledge.tle_line2", "", "sgp4: on-board TLE line 2 (empty: orbit.tle_line2)"),
    Param("wheel_speed_noise_std_rad_s", 0.0, "tachometer white noise per sample and wheel "
          "(own random stream 'sensors.wheel_noise')", "rad/s", non_negative),
])
