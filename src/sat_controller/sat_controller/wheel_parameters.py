"""Parameters of the wheel controller modes (issue 7; merged into the controller schema)."""
from sat_common.parameters import Param, ParameterSchema, non_negative, positive

WHEEL_CONTROLLER = ParameterSchema("controller", [
    # momentum_bias (sat_controller.momentum_bias; docs/wheels.md: sizing)
    Param("bias.momentum_Nms", 0.3, "nominal spin momentum h0 of the pitch bias wheel (along body "
          "+y, the sense of the orbital rate)", "N m s", positive),
    Param("bias.momentum_gain_per_s", 2.0e-3, "k_H of the total-momentum servo T = -k_H (H - H*) "
          "(precession control + momentum management)", "1/s", positive),
    Param("bias.nutation_gain_Nms", 0.05, "k_n of the magnetic nutation damping T = -k_n w_rel "
          "(roll and yaw components)", "N m s/rad", non_negative),
    Param("bias.pitch_bandwidth_rad_s", 0.05, "natural frequency of the wheel pitch loop", "rad/s",
          positive),
    Param("bias.pitch_damping", 0.8, "damping ratio of the wheel pitch loop", "-", positive),
    Param("bias.pitch_rate_limit_deg_s", 0.5, "pitch rate command limit of the wheel loop",
          "deg/s", positive),
    Param("bias.spinup_time_s", 30.0, "wheel speed loop time constant while detumbling (spin-up "
          "to h0)", "s", positive),
    Param("bias.acquire_ratio", 0.3, "detumble -> acquire when |H - H*| / |H*| stays below this",
          "-", positive),
    Param("bias.detumble_ratio", 0.8, "acquire/hold -> detumble when |H - H*| / |H*| exceeds this",
          "-", positive),
    Param("bias.pitch_capture_deg", 10.0, "align -> acquire (the wheel takes the pitch) when the "
          "wheel axis is this close to the orbit normal", "deg", positive),
    Param("bias.pitch_capture_rate_deg_s", 0.05, "... and the roll/yaw rates relative to the "
          "orbital frame are below this", "deg/s", positive),
    Param("bias.dwell_s", 60.0, "how long the acquire entry condition must hold", "s", non_negative),
])
