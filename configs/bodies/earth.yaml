# Earth as a central body, published values (include it as `include: ../configs/bodies/earth.yaml`).
body:
  name: earth
  # GM (TT-compatible): IERS Conventions (2010), Technical Note 36, Table 1.1: 3.986004418e14 m^3/s^2.
  mu_m3ps2: 3.986004418e14
  # Equatorial radius: WGS 84 (NIMA TR8350.2, 3rd ed., 2000): 6378137 m; altitude h = |r| - R
  # is above this sphere, not the ellipsoid.
  radius_m: 6378137.0
  # Nominal mean angular velocity: WGS 84 / IERS Conventions (2010) Table 1.2: 7.292115e-5 rad/s
  # (the sidereal day of 86164.0905 s gives 2 pi / 86164.0905 s = 7.2921159e-5 rad/s).
  rotation_rate_radps: 7.292115e-5
  # Dynamical form factor J2: IERS Conventions (2010) Table 1.1: 1.0826359e-3.
  j2: 1.0826359e-3
