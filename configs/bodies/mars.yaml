# Mars as a central body, published values (include it as `include: ../configs/bodies/mars.yaml`).
# The MAV baseline uses configs/mars.yaml instead: the seed code's values (mu 4.2828314e13,
# Omega 7.088e-5 rad/s, J2 off), kept so that its results stay reproducible.
body:
  name: mars
  # GM: Konopliv et al. (2011), Icarus 211, MRO110B2 gravity field: 42828.3744 km^3/s^2
  #     (NASA GSFC Mars fact sheet: 0.042828e6 km^3/s^2).
  mu_m3ps2: 4.28283744e13
  # MOLA reference sphere of the areoid (Smith et al. 2001, JGR 106 E10), the altitude datum
  # of Mars-GRAM and of the seeds' launch sites; IAU equatorial radius: 3396.19 km.
  radius_m: 3396.0e3
  # Sidereal rotation period 24.622962 h = 88642.663 s (Archinal et al. 2018, IAU WGCCRE:
  # W-dot = 350.89198226 deg/day): 2 pi / 88642.663 s.
  rotation_rate_radps: 7.0882181e-5
  # J2 (unnormalised): NASA GSFC Mars fact sheet, 1960.45e-6.
  j2: 1960.45e-6
