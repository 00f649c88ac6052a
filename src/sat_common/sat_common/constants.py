"""Physical constants the shared parameter schema needs as defaults (SI). The plant's constants
are sat_dynamics.constants, which re-exports these."""
MU_EARTH_M3_S2 = 3.986004418e14        # reference (Basilisk) value; paper A prints 0.3986e15
