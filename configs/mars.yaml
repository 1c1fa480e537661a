# Mars as a central body: seed-000 code values (seed-000 digest §3.3, SPEC §5).
body:
  name: mars
  mu_m3ps2: 4.2828314e13        # gravitational parameter
  radius_m: 3396.0e3            # MOLA reference sphere; altitude h = |r| - R
  rotation_rate_radps: 7.088e-5 # about +z
  j2: 0.0                       # off by default; 1960.45e-6 (seed-001 §3.2) switches it on
