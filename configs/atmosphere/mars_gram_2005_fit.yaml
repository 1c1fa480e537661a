# Mars-GRAM 2005 fit of Petrovic-T (§7.2.1, App. B) at Nili Fossae (21.0 N, 74.5 E), epoch
# 2025-02-28 12:00 UTC, with the FULL-PRECISION coefficients of the author's celestialBody.h
# (docs/model.md §4.1). The 3-decimal tables printed in the thesis are unusable (erratum PT-E9).
# Polynomials are in h = altitude above the MOLA sphere in KILOMETRES:
#   T(h)     = sum_i coefficients_k[i] * h^i            [K], per section [lower, upper)
#   ln rho(h) = sum_i log_density_coefficients[i] * h^i  [rho in kg/m^3], one fit on -0.6..320 km
# The fit is valid up to the top of the last section (320 km): ln rho has its minimum at 320.3 km
# and grows without bound above it, so above 320 km the model continues with
#   rho = rho(320 km) * exp(-(h - 320 km) / upper_density_scale_height_m),  T = upper_temperature_k.
atmosphere:
  model: mars_gram_2005_fit
  mars_gram_2005_fit:
    temperature_sections:
      - lower_altitude_km: -0.6
        upper_altitude_km: 5.04
        coefficients_k: [1.941652034325321e2, 3.415126502921027]
      - lower_altitude_km: 5.04
        upper_altitude_km: 35.53
        coefficients_k: [2.220519114287426e2, -2.129543575042308, 5.776725906697e-3]
      - lower_altitude_km: 35.53
        upper_altitude_km: 75.07
        coefficients_k: [-1.166700024356974e4, 1.407033824881397e3, -68.293490289773885,
                         1.732604336852450, -2.4282109172326e-2, 1.785414835183911e-4,
                         -5.388211105876920e-7]
      - lower_altitude_km: 75.07
        upper_altitude_km: 170.05
        coefficients_k: [2.235938205082397e5, -1.522453634203182e4, 4.473778178802255e2,
                         -7.404992496139436, 7.5523662530184e-2, -4.862260819979541e-4,
                         1.930903736685301e-6, -4.327597099336157e-9, 4.194150230099975e-12]
      - lower_altitude_km: 170.05
        upper_altitude_km: 320.0
        coefficients_k: [136.5]
    log_density_coefficients: [-4.172119763435839, -0.096179484326282, 1.413771036602e-3,
                               -9.603504536940288e-5, 2.272923177465556e-6,
                               -2.883775814622154e-8, 2.145912177247706e-10,
                               -9.620258504409526e-13, 2.558809216119519e-15,
                               -3.724118893425651e-18, 2.287447109373264e-21]
    upper_density_scale_height_m: 25.0e3   # default H above 320 km (docs/model.md §4.1)
    upper_temperature_k: 136.5             # seed §7.2.1 constant above 170.05 km
  gas:                                     # values of the Petrovic-T author's code (docs/model.md §4.5)
    adiabatic_index: 1.35
    molar_mass_kgpmol: 0.04334
    universal_gas_constant_jpmolk: 8.3144598
