# Mars as a central body: the values of the Petrovic-T author's code (docs/model.md §3).
body:
  name: mars
  mu_m3ps2: 4.2828314e13        # gravitational parameter
  radius_m: 3396.0e3            # MOLA reference sphere; altitude h = |r| - R
  rotation_rate_radps: 7.088e-5 # about +z
  j2: 0.0                       # off by default; 1960.45e-6 (Petrovic-LS §3.2) switches it on
