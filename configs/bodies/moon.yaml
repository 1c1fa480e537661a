# The Moon as a central body, published values (include it as `include: ../configs/bodies/moon.yaml`).
# No atmosphere: use `atmosphere: {model: none}` with it.
body:
  name: moon
  # GM: JPL planetary ephemeris DE430 (Folkner et al. 2014, IPN Progress Report 42-196):
  #     4902.800066 km^3/s^2.
  mu_m3ps2: 4.902800066e12
  # Mean radius: IAU WGCCRE (Archinal et al. 2018) and NASA GSFC Moon fact sheet: 1737.4 km.
  radius_m: 1737.4e3
  # Synchronous rotation, sidereal period 27.321661 days = 2360591.5 s (NASA GSFC Moon fact
  # sheet): 2 pi / 2360591.5 s.
  rotation_rate_radps: 2.6616995e-6
  # J2 (unnormalised): NASA GSFC Moon fact sheet, 202.7e-6.
  j2: 202.7e-6
