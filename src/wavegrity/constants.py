"""Physical constants, as used throughout the thesis (§2.6.2).

Both are defaults only: every function takes ``rho`` and ``g`` as arguments.
"""

#: Density of sea water [kg/m^3], thesis §2.6.2.
RHO_SEAWATER = 1030.0
#: Acceleration due to gravity [m/s^2], thesis §2.6.2.
GRAVITY = 9.8
