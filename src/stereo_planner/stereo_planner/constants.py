"""Physical constants of paper B (SI units) [B, section 3]."""

EARTH_RADIUS_M = 6_371_000.0          #: R_Z, spherical Earth [B, assumption 8]
EARTH_RATE_RAD_S = 7.29211e-5         #: omega_Z, Earth rotation rate [B, assumption 9]
EARTH_MU_M3_S2 = 3.986005e14          #: mu, gravitational parameter [B, eq. (5)]
LINE_SPACING_M = 100.0                #: spacing of the computation points [B, eq. (21)-(23), B-1]
