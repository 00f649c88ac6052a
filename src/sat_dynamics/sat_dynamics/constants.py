"""Physical constants (SI). Values the papers print are kept beside the reference values."""
from sat_common.constants import MU_EARTH_M3_S2  # noqa: F401 (the shared schema's default)
MU_EARTH_PAPER_M3_S2 = 0.3986e15       # [A, sec. 4.2]
R_EARTH_M = 6371.0e3                   # [A] A-8, [B]
R_IGRF_M = 6371.2e3                    # IGRF reference radius
MU0_N_A2 = 1.256637e-6                 # [A, eq. (8)] as printed
EARTH_ROTATION_RAD_S = 7.2921159e-5    # sidereal rate
KGF_N = 9.80665                        # 1 kgf = 9.80665 N
# Paper A eq. (10): mu_H / r^3 = 0.3 * 79.6 (R_E/r)^3 A/m (A-7) -> equatorial surface field [T]
PAPER_DIPOLE_SURFACE_T = MU0_N_A2 * 0.3 * 79.6
# IGRF-2020 first-degree Gauss coefficients [T] (g10, g11, h11)
IGRF2020_G10_T = -30926e-9
IGRF2020_G11_T = -2318e-9
IGRF2020_H11_T = 5817e-9
AU_M = 149597870700.0                # astronomical unit (IAU 2012)
